// OpenCV's separable bicubic resize, redone from its documented behaviour and checked bit for bit
// against cv::resize. What makes the bits equal, each point below being something OpenCV does:
//  - the scale is 1 / (out / in) in double (not in / out), the source position
//    (o + 0.5) * scale - 0.5 is formed in double and then rounded to float, and its integer part
//    and fraction are taken in float;
//  - the four weights are Keys' kernel (A = -0.75) computed in float, the fourth being 1 minus the
//    other three, and then used as doubles;
//  - taps outside the image take the edge pixel (replicated border);
//  - rows are resampled along x first, then those results along y, each output the sum of its
//    four products from left to right;
//  - an image that keeps its size is copied, not resampled.
// The file is compiled with -ffp-contract=off, as the rest of the library: a fused multiply-add
// would round differently.
#include "models/cubic_resize.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>

#include "cogstereo/error.hpp"

namespace cogstereo::models {

namespace {

// Where one output index reads along an axis: the source indices first .. first + 3, clamped to
// the image, with their weights.
struct Taps {
  int first = 0;
  float weight[4] = {};
  bool nearEdge = false;  // some of the four indices fall outside the image
};

// Keys' cubic convolution kernel with A = -0.75 at distances t + 1, t, 1 - t, 2 - t, with
// OpenCV's float operations in its order (Horner form); the last weight is 1 minus the others.
void keysWeights(float t, float w[4]) {
  constexpr float A = -0.75f;
  const float before = t + 1.0f, after = 1.0f - t;
  w[0] = ((A * before - 5.0f * A) * before + 8.0f * A) * before - 4.0f * A;
  w[1] = ((A + 2.0f) * t - (A + 3.0f)) * t * t + 1.0f;
  w[2] = ((A + 2.0f) * after - (A + 3.0f)) * after * after + 1.0f;
  w[3] = 1.0f - w[0] - w[1] - w[2];
}

std::vector<Taps> axisTaps(int inSize, int outSize) {
  const double scale = 1.0 / (static_cast<double>(outSize) / inSize);
  std::vector<Taps> taps(static_cast<size_t>(outSize));
  for (int o = 0; o < outSize; ++o) {
    const float position = static_cast<float>((o + 0.5) * scale - 0.5);
    const float whole = std::floor(position);
    Taps& t = taps[static_cast<size_t>(o)];
    t.first = static_cast<int>(whole) - 1;
    t.nearEdge = t.first < 0 || t.first + 3 >= inSize;
    keysWeights(position - whole, t.weight);
  }
  return taps;
}

// One source row resampled along x into out (taps.size() x channels).
void resampleRow(const double* row, int width, int channels, const std::vector<Taps>& taps, double* out) {
  for (const Taps& t : taps) {
    for (int c = 0; c < channels; ++c, ++out) {
      if (t.nearEdge) {
        // OpenCV accumulates the edge columns into a sum that starts at +0.0, which can only
        // change the sign of a zero; kept so that even that agrees.
        double sum = 0.0;
        for (int k = 0; k < 4; ++k) sum += row[std::clamp(t.first + k, 0, width - 1) * channels + c] * t.weight[k];
        *out = sum;
      } else {
        const double* s = row + t.first * channels + c;
        *out = s[0] * t.weight[0] + s[channels] * t.weight[1] + s[2 * channels] * t.weight[2] +
               s[3 * channels] * t.weight[3];
      }
    }
  }
}

}  // namespace

ImageF64 resizeCubic(const ImageF64& image, int outHeight, int outWidth) {
  const auto size = [](int h, int w, int c) {
    return std::to_string(w) + "x" + std::to_string(h) + "x" + std::to_string(c);
  };
  if (image.height < 1 || image.width < 1 || image.channels < 1 || outHeight < 1 || outWidth < 1)
    throw Error(ErrorKind::InvalidArgument, "cubic resize from " + size(image.height, image.width, image.channels) +
                                                " to " + std::to_string(outWidth) + "x" + std::to_string(outHeight) +
                                                ": every size must be positive");
  const size_t rowValues = static_cast<size_t>(image.width) * image.channels;
  if (image.values.size() != rowValues * image.height)
    throw Error(ErrorKind::InvalidArgument, "cubic resize: a " + size(image.height, image.width, image.channels) +
                                                " image holds " + std::to_string(rowValues * image.height) +
                                                " values, got " + std::to_string(image.values.size()));
  if (outHeight == image.height && outWidth == image.width) return image;

  const std::vector<Taps> alongX = axisTaps(image.width, outWidth), alongY = axisTaps(image.height, outHeight);
  const size_t outRowValues = static_cast<size_t>(outWidth) * image.channels;
  std::vector<double> rows(outRowValues * image.height);  // every source row, resampled along x
  for (int y = 0; y < image.height; ++y)
    resampleRow(&image.values[rowValues * y], image.width, image.channels, alongX, &rows[outRowValues * y]);

  ImageF64 out{outHeight, outWidth, image.channels, std::vector<double>(outRowValues * outHeight)};
  for (int y = 0; y < outHeight; ++y) {
    const Taps& t = alongY[static_cast<size_t>(y)];
    const double* r[4];
    double w[4];
    for (int k = 0; k < 4; ++k) {
      r[k] = &rows[outRowValues * std::clamp(t.first + k, 0, image.height - 1)];
      w[k] = t.weight[k];
    }
    double* dst = &out.values[outRowValues * y];
    for (size_t i = 0; i < outRowValues; ++i)
      dst[i] = r[0][i] * w[0] + r[1][i] * w[1] + r[2][i] * w[2] + r[3][i] * w[3];
  }
  return out;
}

}  // namespace cogstereo::models
