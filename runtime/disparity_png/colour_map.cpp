// The colour maps, OpenCV's tables: Turbo (Google's rainbow, perceptually ordered and legible for
// near/far) and Inferno (matplotlib's, dark to bright, for magnitudes such as uncertainty).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "cogstereo/disparity_png.hpp"
#include "disparity_png/picture.hpp"

namespace cogstereo {

const char* colourMapName(ColourMap map) { return map == ColourMap::Turbo ? "turbo" : "inferno"; }

namespace picture {

const cv::Mat& colourTable(ColourMap map) {
  static const auto make = [](int cvMap) {
    cv::Mat ramp(1, 256, CV_8U), bgr;
    for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(0, i) = static_cast<unsigned char>(i);
    cv::applyColorMap(ramp, bgr, cvMap);
    return bgr;
  };
  static const cv::Mat turbo = make(cv::COLORMAP_TURBO), inferno = make(cv::COLORMAP_INFERNO);
  return map == ColourMap::Turbo ? turbo : inferno;
}

}  // namespace picture

std::array<unsigned char, 3> colourAt(ColourMap map, double t) {
  const double clamped = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  const cv::Vec3b c = picture::colourTable(map).at<cv::Vec3b>(0, static_cast<int>(std::lround(clamped * 255.0)));
  return {c[2], c[1], c[0]};
}

}  // namespace cogstereo
