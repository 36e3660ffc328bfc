// Binary PGM (P5) and PPM (P6). Our own reader rather than stb_image's: stb_image 2.27 (Debian
// 12's) returns 16-bit samples in the file's big-endian byte order, and later versions swap them,
// so its 16-bit result depends on the version installed.
#include <algorithm>
#include <cctype>
#include <cstddef>
#include <cstdint>

#include "cogstereo/error.hpp"
#include "io/image_decoders.hpp"

namespace cogstereo {

namespace {

// The header's numbers, read as OpenCV reads them: whitespace and '#' comments (to the end of
// the line) before each number, and one byte after it that ends it.
class HeaderReader {
 public:
  HeaderReader(const std::vector<unsigned char>& file, const std::string& path) : file_(file), path_(path) {}

  int64_t number(const char* what) {
    while (pos_ < file_.size() && !std::isdigit(file_[pos_])) {
      if (file_[pos_] == '#')
        while (pos_ < file_.size() && file_[pos_] != '\n' && file_[pos_] != '\r') ++pos_;
      else if (std::isspace(file_[pos_]))
        ++pos_;
      else
        fail(std::string("expected the ") + what + ", found '" + static_cast<char>(file_[pos_]) + "'");
    }
    if (pos_ >= file_.size()) fail(std::string("the header ends before the ") + what);
    int64_t value = 0;
    for (int digits = 1; pos_ < file_.size() && std::isdigit(file_[pos_]); ++pos_, ++digits) {
      if (digits > 6) fail(std::string("the ") + what + " has more than 6 digits");
      value = value * 10 + (file_[pos_] - '0');
    }
    if (pos_ < file_.size() && !std::isspace(file_[pos_]))
      fail(std::string("the ") + what + " is followed by '" + static_cast<char>(file_[pos_]) +
           "', expected whitespace");
    ++pos_;  // the byte that ends the number
    return value;
  }
  size_t offset() const { return pos_; }
  [[noreturn]] void fail(const std::string& problem) const {
    throw Error(ErrorKind::Io, "cannot read image '" + path_ + "': bad PGM/PPM header: " + problem);
  }

 private:
  const std::vector<unsigned char>& file_;
  const std::string& path_;
  size_t pos_ = 2;  // after the magic "P5" or "P6"
};

}  // namespace

Image8 decodePnm(const std::vector<unsigned char>& file, const std::string& path) {
  HeaderReader header(file, path);
  const int channels = file[1] == '6' ? 3 : 1;
  const int64_t width = header.number("width"), height = header.number("height"), maxval = header.number("maxval");
  if (width < 1 || height < 1) header.fail("the size is " + std::to_string(width) + "x" + std::to_string(height));
  if (maxval < 1 || maxval > 65535) header.fail("maxval is " + std::to_string(maxval) + ", expected 1 to 65535");
  const int bytesPerSample = maxval > 255 ? 2 : 1;
  const size_t samples = static_cast<size_t>(width * height * channels);
  const size_t available = file.size() - std::min(file.size(), header.offset());
  if (available < samples * bytesPerSample)
    throw Error(ErrorKind::Io, "cannot read image '" + path + "': the " + std::to_string(width) + "x" +
                                   std::to_string(height) + " PGM/PPM is truncated: expected " +
                                   std::to_string(samples * bytesPerSample) + " bytes of pixels, found " +
                                   std::to_string(available));
  const unsigned char* data = file.data() + header.offset();
  const int h = static_cast<int>(height), w = static_cast<int>(width);
  if (bytesPerSample == 1) return bgr8FromSamples(data, h, w, channels);
  std::vector<uint16_t> wide(samples);
  for (size_t i = 0; i < samples; ++i) wide[i] = static_cast<uint16_t>(data[2 * i] << 8 | data[2 * i + 1]);
  return bgr8FromSamples(wide.data(), h, w, channels);
}

}  // namespace cogstereo
