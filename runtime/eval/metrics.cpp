// Disparity error metrics over a region of valid ground truth.
#include <cmath>
#include <limits>

#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"

namespace cogstereo {

namespace {

void checkMap(const HostTensor& t, const HostTensor& prediction, const char* what) {
  const Shape& s = t.shape;
  if (s.n != 1 || s.c != 1 || s.isVolume() || static_cast<int64_t>(t.data.size()) != s.numel())
    throw Error(ErrorKind::InvalidArgument, std::string(what) + " must be a 1x1xHxW map, got " + s.str());
  if (s.h != prediction.shape.h || s.w != prediction.shape.w)
    throw Error(ErrorKind::InvalidArgument,
                std::string(what) + " is " + std::to_string(s.w) + "x" + std::to_string(s.h) + " but the prediction " +
                    std::to_string(prediction.shape.w) + "x" + std::to_string(prediction.shape.h));
}

// The mask only splits the pixels that have ground truth, as ETH3D's evaluation reads it (its
// masks hold 255 or not): anything but 255 is occluded. On Middlebury a 0 ("unknown") comes with
// an infinite ground truth, so it is not counted either way.
bool inRegion(float code, EvalRegion region) {
  switch (region) {
    case EvalRegion::All:
      return true;
    case EvalRegion::NonOccluded:
      return code == kMaskNonOccluded;
    case EvalRegion::Occluded:
      return code != kMaskNonOccluded;
  }
  return false;
}

}  // namespace

DisparityMetrics::DisparityMetrics() {
  epe = bad05 = bad1 = bad2 = bad3 = d1 = std::numeric_limits<double>::quiet_NaN();
}

DisparityMetrics evaluateDisparity(const HostTensor& prediction, const HostTensor& groundTruth, const HostTensor* mask,
                                   EvalRegion region) {
  checkMap(prediction, prediction, "the prediction");
  checkMap(groundTruth, prediction, "the ground truth");
  if (mask) checkMap(*mask, prediction, "the mask");
  if (!mask && region != EvalRegion::All)
    throw Error(ErrorKind::InvalidArgument, "the non-occluded and occluded regions need a mask");
  // Counts in integers and the error sum in double, pixel by pixel in order: the same numbers
  // on every machine.
  int64_t n = 0, b05 = 0, b1 = 0, b2 = 0, b3 = 0, d1 = 0;
  double sum = 0.0;
  for (size_t i = 0; i < groundTruth.data.size(); ++i) {
    const float gt = groundTruth.data[i];
    if (!std::isfinite(gt) || (mask && !inRegion(mask->data[i], region))) continue;
    const float p = std::isfinite(prediction.data[i]) ? prediction.data[i] : 0.0f;
    const double err = std::fabs(static_cast<double>(p) - gt);
    ++n;
    sum += err;
    b05 += err > 0.5;
    b1 += err > 1.0;
    b2 += err > 2.0;
    b3 += err > 3.0;
    d1 += err > 3.0 && err > 0.05 * std::fabs(static_cast<double>(gt));
  }
  DisparityMetrics m;
  m.pixels = n;
  if (n == 0) return m;
  const double pct = 100.0 / static_cast<double>(n);
  m.epe = sum / static_cast<double>(n);
  m.bad05 = b05 * pct;
  m.bad1 = b1 * pct;
  m.bad2 = b2 * pct;
  m.bad3 = b3 * pct;
  m.d1 = d1 * pct;
  return m;
}

SceneMetrics evaluateScene(const HostTensor& prediction, const HostTensor& groundTruth,
                           const std::optional<HostTensor>& mask) {
  SceneMetrics s;
  const HostTensor* m = mask ? &*mask : nullptr;
  s.all = evaluateDisparity(prediction, groundTruth, m, EvalRegion::All);
  if (m) {
    s.nonOccluded = evaluateDisparity(prediction, groundTruth, m, EvalRegion::NonOccluded);
    s.occluded = evaluateDisparity(prediction, groundTruth, m, EvalRegion::Occluded);
  }
  return s;
}

DisparityMetrics meanMetrics(const std::vector<DisparityMetrics>& scenes) {
  DisparityMetrics mean;
  int64_t counted = 0;
  double epe = 0, b05 = 0, b1 = 0, b2 = 0, b3 = 0, d1 = 0;
  for (const DisparityMetrics& s : scenes) {
    if (s.pixels == 0) continue;
    ++counted;
    mean.pixels += s.pixels;
    epe += s.epe;
    b05 += s.bad05;
    b1 += s.bad1;
    b2 += s.bad2;
    b3 += s.bad3;
    d1 += s.d1;
  }
  if (counted == 0) return mean;
  const double k = static_cast<double>(counted);
  mean.epe = epe / k;
  mean.bad05 = b05 / k;
  mean.bad1 = b1 / k;
  mean.bad2 = b2 / k;
  mean.bad3 = b3 / k;
  mean.d1 = d1 / k;
  return mean;
}

}  // namespace cogstereo
