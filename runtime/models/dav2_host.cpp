#include "models/dav2_host.hpp"

#include <algorithm>
#include <cmath>

#include "cogstereo/error.hpp"
#include "models/cubic_resize.hpp"

namespace cogstereo::models {

namespace {

constexpr double kMean[3] = {0.485, 0.456, 0.406};
constexpr double kStd[3] = {0.229, 0.224, 0.225};

int64_t multipleOf14(double x, int64_t minimum) {
  const int64_t y = static_cast<int64_t>(std::nearbyint(x / 14.0) * 14.0);  // half-to-even, as np.round
  return y < minimum ? static_cast<int64_t>(std::ceil(x / 14.0) * 14.0) : y;
}

// Keys' cubic convolution kernel with A = -0.75, as PyTorch's bicubic.
void cubicWeights(double t, double w[4]) {
  constexpr double A = -0.75;
  auto near = [](double x) { return ((A + 2) * x - (A + 3)) * x * x + 1; };       // |x| <= 1
  auto far = [](double x) { return ((A * x - 5 * A) * x + 8 * A) * x - 4 * A; };  // 1 < |x| < 2
  w[0] = far(t + 1);
  w[1] = near(t);
  w[2] = near(1 - t);
  w[3] = far(2 - t);
}

}  // namespace

std::pair<int64_t, int64_t> dav2NetworkSize(int64_t h, int64_t w, int64_t inputSize) {
  if (h < 1 || w < 1)
    throw Error(ErrorKind::InvalidArgument, "image size " + std::to_string(w) + "x" + std::to_string(h));
  const double scale = std::max(static_cast<double>(inputSize) / h, static_cast<double>(inputSize) / w);
  return {multipleOf14(scale * h, inputSize), multipleOf14(scale * w, inputSize)};
}

HostTensor dav2Preprocess(const Image8& image, int64_t inputSize) {
  if (inputSize < 14 || inputSize % 14)
    throw Error(ErrorKind::InvalidArgument,
                "input size " + std::to_string(inputSize) + " must be a positive multiple of 14 (the patch size)");
  const auto [nh, nw] = dav2NetworkSize(image.height, image.width, inputSize);
  ImageF64 rgb{image.height, image.width, 3, std::vector<double>(image.bgr.size())};
  for (size_t i = 0; i < image.bgr.size(); i += 3)
    for (size_t c = 0; c < 3; ++c)  // BGR -> RGB, then / 255 (a division, as NumPy does it)
      rgb.values[i + c] = image.bgr[i + 2 - c] / 255.0;
  const ImageF64 resized = resizeCubic(rgb, static_cast<int>(nh), static_cast<int>(nw));
  HostTensor out(Shape{1, 3, nh, nw});
  for (int64_t y = 0; y < nh; ++y)
    for (int64_t x = 0; x < nw; ++x)
      for (int c = 0; c < 3; ++c)
        out.at(0, c, y, x) =
            static_cast<float>((resized.values[static_cast<size_t>((y * nw + x) * 3 + c)] - kMean[c]) / kStd[c]);
  return out;
}

std::vector<float> dav2PositionTable(const std::vector<float>& pretrained, int64_t G, int64_t C, int64_t gridH,
                                     int64_t gridW) {
  if (static_cast<int64_t>(pretrained.size()) != (1 + G * G) * C)
    throw Error(ErrorKind::InvalidArgument, "pos_embed holds " + std::to_string(pretrained.size()) +
                                                " values, expected " + std::to_string((1 + G * G) * C));
  if (gridH == G && gridW == G) return pretrained;  // upstream uses the stored table as is
  std::vector<float> out(static_cast<size_t>((1 + gridH * gridW) * C));
  std::copy(pretrained.begin(), pretrained.begin() + C, out.begin());  // the class position is never resized
  const double scaleH = (gridH + 0.1) / G, scaleW = (gridW + 0.1) / G;
  for (int64_t oy = 0; oy < gridH; ++oy) {
    const double sy = (oy + 0.5) / scaleH - 0.5;
    const double fy = std::floor(sy);
    double wy[4];
    cubicWeights(sy - fy, wy);
    for (int64_t ox = 0; ox < gridW; ++ox) {
      const double sx = (ox + 0.5) / scaleW - 0.5;
      const double fx = std::floor(sx);
      double wx[4];
      cubicWeights(sx - fx, wx);
      for (int64_t c = 0; c < C; ++c) {
        double acc = 0.0;
        for (int i = 0; i < 4; ++i) {
          const int64_t y = std::clamp<int64_t>(static_cast<int64_t>(fy) - 1 + i, 0, G - 1);
          double row = 0.0;
          for (int j = 0; j < 4; ++j) {
            const int64_t x = std::clamp<int64_t>(static_cast<int64_t>(fx) - 1 + j, 0, G - 1);
            row += wx[j] * pretrained[static_cast<size_t>((1 + y * G + x) * C + c)];
          }
          acc += wy[i] * row;
        }
        out[static_cast<size_t>((1 + oy * gridW + ox) * C + c)] = static_cast<float>(acc);
      }
    }
  }
  return out;
}

}  // namespace cogstereo::models
