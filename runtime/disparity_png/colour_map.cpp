// The colour maps, OpenCV's tables: Turbo (Google's rainbow, perceptually ordered and legible for
// near/far) and Inferno (matplotlib's, dark to bright, for magnitudes such as uncertainty).
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

#include "cogstereo/disparity_png.hpp"

namespace cogstereo {

const char* colourMapName(ColourMap map) { return map == ColourMap::Turbo ? "turbo" : "inferno"; }

std::array<unsigned char, 3> colourAt(ColourMap map, double t) {
  const double clamped = std::isfinite(t) ? std::clamp(t, 0.0, 1.0) : 0.0;
  cv::Mat level(1, 1, CV_8U, cv::Scalar(std::lround(clamped * 255.0)));
  cv::Mat bgr;
  cv::applyColorMap(level, bgr, map == ColourMap::Turbo ? cv::COLORMAP_TURBO : cv::COLORMAP_INFERNO);
  const cv::Vec3b c = bgr.at<cv::Vec3b>(0, 0);
  return {c[2], c[1], c[0]};
}

}  // namespace cogstereo
