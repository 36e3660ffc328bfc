#include "disparity_png/picture.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>

#include "cogstereo/error.hpp"

namespace cogstereo::picture {

namespace {

constexpr int kBarGap = 6, kBarWidth = 16, kLabelWidth = 64;
const cv::Scalar kWhite(255, 255, 255), kInk(40, 40, 40);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kFontScale = 0.4;

void text(cv::Mat& image, const std::string& s, cv::Point at) {
  cv::putText(image, s, at, kFont, kFontScale, kInk, 1, cv::LINE_AA);
}

}  // namespace

void checkMap(const HostTensor& map, const std::string& what) {
  if (map.shape.n != 1 || map.shape.c != 1 || map.shape.isVolume() || map.shape.h < 1 || map.shape.w < 1 ||
      static_cast<int64_t>(map.data.size()) != map.shape.numel())
    throw Error(ErrorKind::InvalidArgument, what + ": expected a 1x1xHxW map, got " + map.shape.str());
}

void writePng(const std::string& path, const cv::Mat& image) {
  bool written = false;
  try {
    written = cv::imwrite(path, image);
  } catch (const cv::Exception&) {  // OpenCV throws for some unwritable paths, returns false for others
  }
  if (!written) throw Error(ErrorKind::Io, "cannot write '" + path + "'");
}

ValueRange finiteRange(const HostTensor& map) {
  bool any = false;
  ValueRange r;
  for (float v : map.data) {
    if (!std::isfinite(v)) continue;
    r.lo = any ? std::min(r.lo, double(v)) : v;
    r.hi = any ? std::max(r.hi, double(v)) : v;
    any = true;
  }
  return r;
}

cv::Mat colourise(const HostTensor& map, ColourMap colours, ValueRange range) {
  const cv::Mat& lut = colourTable(colours);
  const int h = static_cast<int>(map.shape.h), w = static_cast<int>(map.shape.w);
  cv::Mat out(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  const double span = range.hi - range.lo;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const float v = map.data[static_cast<size_t>(y) * w + x];
      if (!std::isfinite(v)) continue;
      const double t = span > 0 ? (v - range.lo) / span : 0.0;
      out.at<cv::Vec3b>(y, x) = lut.at<cv::Vec3b>(0, static_cast<int>(std::lround(std::clamp(t, 0.0, 1.0) * 255.0)));
    }
  return out;
}

std::string formatValue(double v, ValueRange range) {
  const double span = range.hi - range.lo;
  const int decimals = span >= 100 ? 0 : span >= 10 ? 1 : span >= 1 ? 2 : 3;
  char s[32];
  std::snprintf(s, sizeof s, "%.*f", decimals, v);
  return s;
}

cv::Mat withColourBar(const cv::Mat& image, ColourMap colours, ValueRange range, const std::string& label) {
  constexpr int top = 14;  // room for the label above the bar
  const int h = std::max(image.rows, 48);
  cv::Mat out(h + top, image.cols + kBarGap + kBarWidth + kLabelWidth, CV_8UC3, kWhite);
  image.copyTo(out(cv::Rect(0, top, image.cols, image.rows)));
  const int x0 = image.cols + kBarGap;
  for (int y = 0; y < h; ++y) {  // the top row is the maximum
    const auto c = colourAt(colours, h > 1 ? 1.0 - double(y) / (h - 1) : 1.0);
    cv::line(out, {x0, top + y}, {x0 + kBarWidth - 1, top + y}, cv::Scalar(c[2], c[1], c[0]));
  }
  text(out, label, {x0, top - 4});
  const int tx = x0 + kBarWidth + 4;
  text(out, formatValue(range.hi, range), {tx, top + 9});
  text(out, formatValue((range.lo + range.hi) / 2, range), {tx, top + h / 2 + 4});
  text(out, formatValue(range.lo, range), {tx, top + h - 1});
  return out;
}

double errorImage(const HostTensor& disparity, const HostTensor& gt, double threshold, cv::Mat& out) {
  const int h = static_cast<int>(gt.shape.h), w = static_cast<int>(gt.shape.w);
  out = cv::Mat(h, w, CV_8UC3, cv::Scalar(0, 0, 0));
  int64_t valid = 0, bad = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const size_t i = static_cast<size_t>(y) * w + x;
      if (!std::isfinite(gt.data[i])) continue;
      ++valid;
      const double e = std::fabs(double(disparity.data[i]) - gt.data[i]);
      if (!(e <= threshold)) {
        ++bad;
        out.at<cv::Vec3b>(y, x) = {0, 0, 230};
      } else {
        const auto level = static_cast<unsigned char>(std::lround(245.0 - 165.0 * e / threshold));
        out.at<cv::Vec3b>(y, x) = {level, level, level};
      }
    }
  return valid ? 100.0 * double(bad) / double(valid) : 0.0;
}

cv::Mat titled(const cv::Mat& image, const std::string& title) {
  constexpr int strip = 18;
  cv::Mat out(image.rows + strip, image.cols, CV_8UC3, kWhite);
  image.copyTo(out(cv::Rect(0, strip, image.cols, image.rows)));
  cv::putText(out, title, {2, 13}, kFont, 0.45, kInk, 1, cv::LINE_AA);
  return out;
}

}  // namespace cogstereo::picture
