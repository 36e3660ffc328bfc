// Reading images through OpenCV (PFM through our reader).
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"
#include "io/pfm_image.hpp"

namespace cogstereo {

namespace {

bool isPfm(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  char magic[3] = {};
  f.read(magic, 3);
  return f && magic[0] == 'P' && (magic[1] == 'f' || magic[1] == 'F') && std::isspace(static_cast<unsigned char>(magic[2]));
}

// A PFM image as 8-bit BGR: values clamped to 0..255 and rounded (PF is stored RGB).
cv::Mat pfmAs8Bit(const std::string& path) {
  const PfmImage img = readPfmImage(path);
  cv::Mat m(static_cast<int>(img.height), static_cast<int>(img.width), img.channels == 3 ? CV_8UC3 : CV_8UC1);
  for (int64_t y = 0; y < img.height; ++y)
    for (int64_t x = 0; x < img.width; ++x)
      for (int64_t c = 0; c < img.channels; ++c) {
        const float v = img.values[static_cast<size_t>((y * img.width + x) * img.channels + c)];
        const float clamped = std::isnan(v) ? 0.0f : std::fmin(std::fmax(v, 0.0f), 255.0f);
        const int64_t channel = img.channels == 3 ? 2 - c : 0;
        m.ptr<unsigned char>(static_cast<int>(y))[x * img.channels + channel] =
            static_cast<unsigned char>(std::lround(clamped));
      }
  return m;
}

}  // namespace

Image8 readImage8(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorKind::Io, "cannot read image '" + path + "': no such file");
  if (fs::is_directory(path, ec)) throw Error(ErrorKind::Io, "cannot read image '" + path + "': it is a directory");
  if (!std::ifstream(path).good()) throw Error(ErrorKind::Io, "cannot read image '" + path + "': not readable");
  if (fs::file_size(path, ec) == 0) throw Error(ErrorKind::Io, "cannot read image '" + path + "': the file is empty");
  cv::Mat m = isPfm(path) ? pfmAs8Bit(path) : cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty())
    throw Error(ErrorKind::Io, "cannot read image '" + path +
                                   "': not an image in a supported format (PNG, JPEG, PPM/PGM, PFM, BMP, TIFF) or damaged");
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  else if (m.depth() != CV_8U)
    throw Error(ErrorKind::Unsupported, "image '" + path + "' has an unsupported pixel depth (8 or 16 bit, or PFM)");
  if (m.channels() == 1) cv::cvtColor(m, m, cv::COLOR_GRAY2BGR);
  else if (m.channels() == 4) cv::cvtColor(m, m, cv::COLOR_BGRA2BGR);
  else if (m.channels() != 3)
    throw Error(ErrorKind::Unsupported, "image '" + path + "' has " + std::to_string(m.channels()) + " channels");
  Image8 img;
  img.height = m.rows;
  img.width = m.cols;
  img.bgr.resize(static_cast<size_t>(m.rows) * m.cols * 3);
  for (int y = 0; y < m.rows; ++y) std::memcpy(&img.bgr[static_cast<size_t>(y) * m.cols * 3], m.ptr(y), m.cols * 3);
  return img;
}

}  // namespace cogstereo
