// The Huffman tables of a JPEG, checked before stb_image decodes it: the stb_image Debian 12
// ships (git 2022-09-08) builds a table from its 16 code counts without checking that they sum
// to at most 256, and writes past the table's 257 entries when they do (found by the fuzz test
// under UBSan: tests/runtime/test_input_fuzz.cpp).
#include <algorithm>

#include "cogstereo/error.hpp"
#include "io/image_decoders.hpp"

namespace cogstereo {

bool isJpeg(const std::vector<unsigned char>& file) {
  return file.size() >= 3 && file[0] == 0xff && file[1] == 0xd8 && file[2] == 0xff;
}

void checkJpegHuffmanTables(const std::vector<unsigned char>& file, const std::string& path) {
  auto damaged = [&](const std::string& why) {
    throw Error(ErrorKind::Io, "cannot read image '" + path + "': damaged JPEG: " + why);
  };
  const size_t n = file.size();
  size_t at = 2;  // after SOI
  while (at + 4 <= n) {
    if (file[at] != 0xff) {  // entropy-coded data after a scan: up to the next marker
      ++at;
      continue;
    }
    const unsigned char marker = file[at + 1];
    if (marker == 0x00 || marker == 0xff || (marker >= 0xd0 && marker <= 0xd7) || marker == 0x01) {
      at += marker == 0xff ? 1 : 2;  // a stuffed byte, fill, restart or TEM marker: no length
      continue;
    }
    if (marker == 0xd9) return;  // EOI
    const size_t length = size_t(file[at + 2]) << 8 | file[at + 3];
    if (marker == 0xc4) {  // DHT: tables of 1 + 16 counts + sum(counts) values
      // A length past the end still has its tables read (stb_image reads zeros past the end).
      const size_t end = std::min(n, at + 2 + length);
      for (size_t t = at + 4; t < end;) {
        size_t codes = 0;
        for (size_t i = 1; i <= 16 && t + i < end; ++i) codes += file[t + i];
        if (codes > 256)
          damaged("the Huffman table at byte " + std::to_string(t) + " declares " + std::to_string(codes) +
                  " codes; a table has at most 256");
        t += 17 + codes;
      }
    }
    if (length < 2 || at + 2 + length > n) return;  // truncated: stb_image reports it
    at += 2 + length;
  }
}

}  // namespace cogstereo
