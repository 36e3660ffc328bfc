// readImage8: the format from the file's first bytes, then its decoder (io/image_decoders.hpp).
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string_view>

#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"
#include "io/image_decoders.hpp"
#include "io/pfm_image.hpp"

namespace cogstereo {

namespace {

using Bytes = std::vector<unsigned char>;

bool startsWith(const Bytes& file, std::string_view magic) {
  return file.size() >= magic.size() && std::equal(magic.begin(), magic.end(), file.begin());
}
// "P" + one of `kinds` + whitespace: the netpbm family's magic.
bool isNetpbm(const Bytes& file, std::string_view kinds) {
  return file.size() >= 3 && file[0] == 'P' && kinds.find(static_cast<char>(file[1])) != std::string_view::npos &&
         std::isspace(file[2]);
}
uint32_t littleEndian(const Bytes& file, size_t at, int bytes) {
  uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = v << 8 | file[at + i];
  return v;
}

// Formats OpenCV used to read for us that no decoder here reads (or reads as OpenCV did), named
// so that the error can say which; "" for any other file.
std::string refusedFormat(const Bytes& file) {
  if (startsWith(file, std::string_view("II*\0", 4)) || startsWith(file, std::string_view("MM\0*", 4))) return "TIFF";
  if (isNetpbm(file, "1234")) return "plain-text or 1-bit PBM/PGM/PPM (P1 to P4)";
  if (isNetpbm(file, "7")) return "PAM (P7)";
  if (startsWith(file, "BM") && file.size() >= 34) {
    const bool os2 = littleEndian(file, 14, 4) == 12;  // BITMAPCOREHEADER: 16-bit fields, no compression
    const uint32_t bitsPerPixel = littleEndian(file, os2 ? 24 : 28, 2),
                   compression = os2 ? 0 : littleEndian(file, 30, 4);
    if (compression == 1 || compression == 2) return "RLE-compressed BMP";
    // stb_image widens 5- and 6-bit channels by repeating their bits, OpenCV by a shift alone:
    // the pixels would differ by up to 7 levels.
    if (bitsPerPixel == 16) return "16-bit BMP";
  }
  return "";
}

Bytes readFile(const std::string& path, uintmax_t size) {
  Bytes file(static_cast<size_t>(size));
  std::ifstream f(path, std::ios::binary);
  if (!f.read(reinterpret_cast<char*>(file.data()), static_cast<std::streamsize>(size)))
    throw Error(ErrorKind::Io,
                "cannot read image '" + path + "': reading its " + std::to_string(size) + " bytes failed");
  return file;
}

// A PFM image as 8 bit: values clamped to 0..255 and rounded, NaN as 0.
Image8 pfmAs8Bit(const std::string& path) {
  const PfmImage img = readPfmImage(path);
  std::vector<uint8_t> samples(img.values.size());
  for (size_t i = 0; i < samples.size(); ++i) {
    const float v = img.values[i];
    samples[i] = static_cast<uint8_t>(std::lround(std::isnan(v) ? 0.0f : std::fmin(std::fmax(v, 0.0f), 255.0f)));
  }
  return bgr8FromSamples(samples.data(), static_cast<int>(img.height), static_cast<int>(img.width),
                         static_cast<int>(img.channels));
}

}  // namespace

Image8 readImage8(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorKind::Io, "cannot read image '" + path + "': no such file");
  if (fs::is_directory(path, ec)) throw Error(ErrorKind::Io, "cannot read image '" + path + "': it is a directory");
  if (!std::ifstream(path).good()) throw Error(ErrorKind::Io, "cannot read image '" + path + "': not readable");
  const uintmax_t size = fs::file_size(path, ec);
  if (ec) throw Error(ErrorKind::Io, "cannot read image '" + path + "': its size is unknown (" + ec.message() + ")");
  if (size == 0) throw Error(ErrorKind::Io, "cannot read image '" + path + "': the file is empty");
  const Bytes file = readFile(path, size);
  if (isNetpbm(file, "fF")) return pfmAs8Bit(path);
  if (isNetpbm(file, "56")) return decodePnm(file, path);
  if (const std::string format = refusedFormat(file); !format.empty())
    throw Error(ErrorKind::Unsupported,
                "cannot read image '" + path + "': " + format +
                    " is not supported; convert it to PNG (read: PNG, JPEG, BMP, PGM/PPM, PFM)");
  return decodeWithStb(file, path);
}

}  // namespace cogstereo
