#pragma once
// The bicubic resize Depth-Anything-V2's preprocessing runs: upstream calls cv2.resize with
// INTER_CUBIC on a float64 image, and our goldens hold its bits, so this reproduces OpenCV 4.6's
// cv::resize(INTER_CUBIC) on CV_64F images bit for bit without linking OpenCV
// (tests/runtime/test_cubic_resize.cpp compares the two with memcmp).
#include <vector>

namespace cogstereo::models {

// An interleaved H x W x channels image of doubles, row by row.
struct ImageF64 {
  int height = 0, width = 0, channels = 0;
  std::vector<double> values;
};

// `image` resized to outHeight x outWidth, each channel on its own. Throws Error(InvalidArgument)
// when a size is not positive or values does not hold height * width * channels numbers.
ImageF64 resizeCubic(const ImageF64& image, int outHeight, int outWidth);

}  // namespace cogstereo::models
