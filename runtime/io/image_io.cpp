// Reading images through OpenCV and writing maps as PFM and colour-mapped PNG.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>
#include <fstream>

#include "cogstereo/error.hpp"
#include "cogstereo/io.hpp"

namespace cogstereo {

namespace {
void checkMap(const HostTensor& map, const std::string& path) {
  if (map.shape.n != 1 || map.shape.c != 1 || static_cast<int64_t>(map.data.size()) != map.shape.numel())
    throw Error(ErrorKind::InvalidArgument, "cannot write '" + path + "': expected a 1x1xHxW map, got " + map.shape.str());
}
}  // namespace

Image8 readImage8(const std::string& path) {
  if (!std::ifstream(path).good()) throw Error(ErrorKind::Io, "cannot read image '" + path + "': no such file or not readable");
  cv::Mat m = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (m.empty()) throw Error(ErrorKind::Io, "cannot read image '" + path + "': missing, unreadable or not an image");
  if (m.depth() == CV_16U) m.convertTo(m, CV_8U, 1.0 / 257.0);
  else if (m.depth() == CV_32F || m.depth() == CV_64F) m.convertTo(m, CV_8U, 255.0);
  else if (m.depth() != CV_8U)
    throw Error(ErrorKind::Unsupported, "image '" + path + "' has an unsupported pixel depth");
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

void writePfm(const std::string& path, const HostTensor& map) {
  checkMap(map, path);
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  if (!f) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
  const int64_t h = map.shape.h, w = map.shape.w;
  f << "Pf\n" << w << " " << h << "\n-1\n";  // negative scale: little endian
  for (int64_t y = h - 1; y >= 0; --y)
    f.write(reinterpret_cast<const char*>(&map.data[static_cast<size_t>(y * w)]), static_cast<std::streamsize>(w * 4));
  if (!f) throw Error(ErrorKind::Io, "writing '" + path + "' failed");
}

HostTensor readPfm(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw Error(ErrorKind::Io, "cannot read '" + path + "'");
  std::string magic;
  int64_t w = 0, h = 0;
  double scale = 0;
  f >> magic >> w >> h >> scale;
  f.get();  // the single whitespace byte before the data
  if (magic != "Pf" || w < 1 || h < 1 || w > (1 << 20) || h > (1 << 20) || scale == 0)
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' is not a single-channel PFM (expected a \"Pf\" header)");
  HostTensor map(Shape{1, 1, h, w});
  for (int64_t y = h - 1; y >= 0; --y)
    f.read(reinterpret_cast<char*>(&map.data[static_cast<size_t>(y * w)]), static_cast<std::streamsize>(w * 4));
  if (!f) throw Error(ErrorKind::InvalidArgument, "'" + path + "' is truncated: expected " + std::to_string(w) + "x" +
                                                       std::to_string(h) + " floats");
  if (scale > 0)  // big endian
    for (float& v : map.data) {
      uint32_t u;
      std::memcpy(&u, &v, 4);
      u = __builtin_bswap32(u);
      std::memcpy(&v, &u, 4);
    }
  return map;
}

void writeColorPng(const std::string& path, const HostTensor& map) {
  checkMap(map, path);
  cv::Mat m(static_cast<int>(map.shape.h), static_cast<int>(map.shape.w), CV_32F, const_cast<float*>(map.data.data()));
  double lo = 0, hi = 0;
  cv::Mat finite = m == m;  // NaN-free mask
  cv::minMaxLoc(m, &lo, &hi, nullptr, nullptr, finite);
  cv::Mat gray;
  m.convertTo(gray, CV_8U, hi > lo ? 255.0 / (hi - lo) : 0.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
  cv::Mat colour;
  cv::applyColorMap(gray, colour, cv::COLORMAP_INFERNO);
  if (!cv::imwrite(path, colour)) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
}

}  // namespace cogstereo
