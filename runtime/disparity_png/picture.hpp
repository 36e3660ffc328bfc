#pragma once
// The pieces the PNG pictures are made of, as OpenCV images (BGR, 8 bit): a map through a colour
// map, its colour bar with the value range, a titled tile. Shared by writeColorPng and the panel.
#include <opencv2/core.hpp>

#include <string>

#include "cogstereo/disparity_png.hpp"
#include "cogstereo/tensor.hpp"

namespace cogstereo::picture {

// An Error(InvalidArgument) starting with `what` unless the map is 1x1xHxW and whole.
void checkMap(const HostTensor& map, const std::string& what);
// An Error(Io) naming the path when the PNG cannot be written.
void writePng(const std::string& path, const cv::Mat& image);

// The finite values' minimum and maximum (0, 0 when there are none).
struct ValueRange {
  double lo = 0.0, hi = 0.0;
};
ValueRange finiteRange(const HostTensor& map);

// The colour map's 256 entries, 1 x 256 BGR, built once.
const cv::Mat& colourTable(ColourMap map);

// Each finite value v as the colour at (v - lo) / (hi - lo); non-finite values black.
cv::Mat colourise(const HostTensor& map, ColourMap colours, ValueRange range);

// The image with a colour bar to its right, labelled with the range's ends and middle, and the
// label (the unit) above the bar.
cv::Mat withColourBar(const cv::Mat& image, ColourMap colours, ValueRange range, const std::string& label);

// |d - gt| where the ground truth is finite: white at 0 to dark grey at the threshold, red past
// it (or where the disparity is not finite), black without ground truth. Returns the share (%)
// of bad pixels among those with ground truth.
double errorImage(const HostTensor& disparity, const HostTensor& gt, double threshold, cv::Mat& out);

// The image on a white strip carrying the title above it.
cv::Mat titled(const cv::Mat& image, const std::string& title);

// A value as the bar labels it: fewer decimals for a wider range.
std::string formatValue(double v, ValueRange range);

}  // namespace cogstereo::picture
