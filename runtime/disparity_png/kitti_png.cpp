// KITTI's 16-bit disparity PNGs: disparity * 256, 0 = no value. Through OpenCV
// (cogstereo_tools), whose PNG encoder keeps the CLI's --kitti files as they were.
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <limits>

#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"
#include "disparity_png/opencv_read.hpp"

namespace cogstereo {

void writeKittiPng(const std::string& path, const HostTensor& disparity) {
  const Shape& s = disparity.shape;
  if (s.n != 1 || s.c != 1 || s.isVolume() || static_cast<int64_t>(disparity.data.size()) != s.numel())
    throw Error(ErrorKind::InvalidArgument,
                "cannot write '" + path + "': expected a 1x1xHxW disparity, got " + s.str());
  cv::Mat m(static_cast<int>(s.h), static_cast<int>(s.w), CV_16UC1);
  for (int64_t y = 0; y < s.h; ++y)
    for (int64_t x = 0; x < s.w; ++x) {
      const double d = disparity.at(0, 0, y, x);
      const double scaled = std::isfinite(d) ? std::round(d * 256.0) : 0.0;
      m.at<uint16_t>(static_cast<int>(y), static_cast<int>(x)) =
          static_cast<uint16_t>(std::fmin(std::fmax(scaled, 0.0), 65535.0));
    }
  if (!cv::imwrite(path, m)) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
}

HostTensor readKittiPng(const std::string& path) {
  const cv::Mat m = readUnchanged(path, "KITTI disparity");
  if (m.depth() != CV_16U || m.channels() != 1)
    throw Error(ErrorKind::InvalidArgument, "'" + path + "' is not a KITTI disparity PNG (expected 16-bit grey, got " +
                                                std::to_string(m.channels()) + " channel(s) of " +
                                                (m.depth() == CV_8U    ? "8 bit"
                                                 : m.depth() == CV_16U ? "16 bit"
                                                                       : "another depth") +
                                                ")");
  HostTensor d(Shape{1, 1, m.rows, m.cols});
  for (int y = 0; y < m.rows; ++y)
    for (int x = 0; x < m.cols; ++x) {
      const uint16_t v = m.at<uint16_t>(y, x);
      d.at(0, 0, y, x) = v == 0 ? std::numeric_limits<float>::infinity() : static_cast<float>(v) / 256.0f;
    }
  return d;
}

}  // namespace cogstereo
