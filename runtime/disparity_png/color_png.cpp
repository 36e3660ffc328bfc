// The colour-mapped PNG of a map, through OpenCV (cogstereo_tools): its scaling, Inferno colour
// map and PNG encoder give the CLI's --png files, byte for byte as before the library split.
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>

#include "cogstereo/disparity_png.hpp"
#include "cogstereo/error.hpp"

namespace cogstereo {

void writeColorPng(const std::string& path, const HostTensor& map) {
  if (map.shape.n != 1 || map.shape.c != 1 || map.shape.isVolume() ||
      static_cast<int64_t>(map.data.size()) != map.shape.numel())
    throw Error(ErrorKind::InvalidArgument,
                "cannot write '" + path + "': expected a 1x1xHxW map, got " + map.shape.str());
  cv::Mat m(static_cast<int>(map.shape.h), static_cast<int>(map.shape.w), CV_32F, const_cast<float*>(map.data.data()));
  cv::Mat finite(m.size(), CV_8U);
  for (int64_t i = 0; i < map.shape.numel(); ++i)
    finite.data[i] = std::isfinite(map.data[static_cast<size_t>(i)]) ? 255 : 0;
  double lo = 0, hi = 0;
  cv::minMaxLoc(m, &lo, &hi, nullptr, nullptr, finite);
  cv::Mat gray;
  m.convertTo(gray, CV_8U, hi > lo ? 255.0 / (hi - lo) : 0.0, hi > lo ? -lo * 255.0 / (hi - lo) : 0.0);
  gray.setTo(0, finite == 0);
  cv::Mat colour;
  cv::applyColorMap(gray, colour, cv::COLORMAP_INFERNO);
  if (!cv::imwrite(path, colour)) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
}

}  // namespace cogstereo
