// OpenCV's semi-global block matching, the classical baseline `cogstereo eval --model sgbm` scores
// beside the networks with the same metrics (docs/design.md §6 gives its Motorcycle figures).
#include <limits>
#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"

namespace cogstereo {

namespace {

// Pixels SGBM leaves without a match (negative) take the smaller of the nearest matched
// disparities to their left and right in the row: the background, which is what an occlusion
// next to a foreground edge shows. A row with no match at all gets 0.
void fillHolesWithBackground(HostTensor& d, int height, int width) {
  constexpr float kNone = std::numeric_limits<float>::infinity();
  std::vector<float> fromLeft(width), fromRight(width);
  for (int y = 0; y < height; ++y) {
    float* row = &d.data[static_cast<size_t>(y) * width];
    float last = kNone;
    for (int x = 0; x < width; ++x) fromLeft[x] = last = row[x] >= 0.0f ? row[x] : last;
    last = kNone;
    for (int x = width - 1; x >= 0; --x) fromRight[x] = last = row[x] >= 0.0f ? row[x] : last;
    for (int x = 0; x < width; ++x)
      if (row[x] < 0.0f) {
        const float fill = std::min(fromLeft[x], fromRight[x]);
        row[x] = fill == kNone ? 0.0f : fill;
      }
  }
}

}  // namespace

HostTensor sgbmDisparity(const Image8& left, const Image8& right, const SgbmOptions& options) {
  if (left.height != right.height || left.width != right.width)
    throw Error(ErrorKind::InvalidArgument, "sgbm: the images are " + std::to_string(left.width) + "x" +
                                                std::to_string(left.height) + " and " + std::to_string(right.width) +
                                                "x" + std::to_string(right.height) + ", expected one size");
  if (options.numDisparities < 16 || options.numDisparities % 16)
    throw Error(ErrorKind::InvalidArgument, "sgbm: numDisparities is " + std::to_string(options.numDisparities) +
                                                ", expected a positive multiple of 16");
  // OpenCV 4.6 aborts or crashes (not throws) on images no wider than the disparities searched.
  if (left.width <= options.numDisparities)
    throw Error(ErrorKind::InvalidArgument,
                "sgbm: the images are " + std::to_string(left.width) + " pixels wide, expected more than the " +
                    std::to_string(options.numDisparities) + " disparities searched (--sgbm-disparities)");
  const int area = options.blockSize * options.blockSize * 3;
  cv::Ptr<cv::StereoSGBM> sgbm =
      cv::StereoSGBM::create(0, options.numDisparities, options.blockSize, 8 * area, 32 * area, 1, 0,
                             options.uniquenessRatio, 0, 0, cv::StereoSGBM::MODE_SGBM_3WAY);
  const cv::Mat l(left.height, left.width, CV_8UC3, const_cast<unsigned char*>(left.bgr.data()));
  const cv::Mat r(right.height, right.width, CV_8UC3, const_cast<unsigned char*>(right.bgr.data()));
  cv::Mat fixedPoint;  // 16 x disparity, CV_16S; below 0 where there is no match
  sgbm->compute(l, r, fixedPoint);
  HostTensor d(Shape{1, 1, left.height, left.width});
  for (int y = 0; y < left.height; ++y)
    for (int x = 0; x < left.width; ++x) d.at(0, 0, y, x) = fixedPoint.at<int16_t>(y, x) / 16.0f;
  fillHolesWithBackground(d, left.height, left.width);
  return d;
}

}  // namespace cogstereo
