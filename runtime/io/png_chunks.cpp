// The chunk structure and CRCs of a PNG, checked before stb_image decodes it: stb_image checks
// neither, so a flipped bit in the pixel data could decode to other pixels without an error.
#include <array>
#include <cstring>

#include "cogstereo/error.hpp"
#include "io/image_decoders.hpp"

namespace cogstereo {

namespace {

// CRC-32 as PNG defines it (ISO 3309, polynomial 0xedb88320, reflected).
uint32_t crc32(const unsigned char* data, size_t size) {
  static const std::array<uint32_t, 256> table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t n = 0; n < 256; ++n) {
      uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xedb88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  uint32_t c = 0xffffffffu;
  for (size_t i = 0; i < size; ++i) c = table[(c ^ data[i]) & 0xff] ^ (c >> 8);
  return c ^ 0xffffffffu;
}

uint32_t bigEndian32(const unsigned char* p) {
  return uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 | uint32_t(p[2]) << 8 | uint32_t(p[3]);
}

}  // namespace

bool isPng(const std::vector<unsigned char>& file) {
  static const unsigned char signature[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  return file.size() >= 8 && std::memcmp(file.data(), signature, 8) == 0;
}

void checkPngChunks(const std::vector<unsigned char>& file, const std::string& path) {
  auto damaged = [&](const std::string& why) {
    throw Error(ErrorKind::Io, "cannot read image '" + path + "': damaged PNG: " + why);
  };
  size_t at = 8;
  while (true) {
    if (file.size() - at < 12)
      damaged("it ends at byte " + std::to_string(file.size()) + " without its IEND chunk (truncated?)");
    const uint32_t length = bigEndian32(&file[at]);
    const std::string type(reinterpret_cast<const char*>(&file[at + 4]), 4);
    if (length > file.size() - at - 12)
      damaged("chunk '" + type + "' at byte " + std::to_string(at) + " declares " + std::to_string(length) +
              " bytes, " + std::to_string(file.size() - at - 12) + " remain (truncated?)");
    if (crc32(&file[at + 4], length + 4) != bigEndian32(&file[at + 8 + length]))
      damaged("chunk '" + type + "' at byte " + std::to_string(at) + " fails its CRC");
    if (type == "IEND") return;
    at += 12 + length;
  }
}

}  // namespace cogstereo
