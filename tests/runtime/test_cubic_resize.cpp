// Our cubic resize (models/cubic_resize.hpp) against OpenCV's cv::resize(INTER_CUBIC) on CV_64F
// images, compared with memcmp: DAv2's preprocessing depends on every bit of it.
#include <doctest/doctest.h>

#include <opencv2/imgproc.hpp>

#include <cstring>
#include <random>
#include <string>

#include "cogstereo/error.hpp"
#include "models/cubic_resize.hpp"
#include "models/dav2_host.hpp"

using namespace cogstereo;
using namespace cogstereo::models;

namespace {

enum class Values { UnitRange, Overshooting, SignedZeros };

ImageF64 randomImage(std::mt19937& rng, int h, int w, int channels, Values kind) {
  ImageF64 img{h, w, channels, std::vector<double>(static_cast<size_t>(h) * w * channels)};
  std::uniform_int_distribution<int> byte(0, 255);
  std::uniform_real_distribution<double> wide(-2.0, 3.0);
  for (double& v : img.values) {
    if (kind == Values::UnitRange)
      v = byte(rng) / 255.0;  // what DAv2 resizes: 8-bit RGB / 255
    else if (kind == Values::Overshooting)
      v = wide(rng);
    else
      v = byte(rng) < 128 ? 0.0 : -0.0;
  }
  return img;
}

// memcmp of ours and OpenCV's; a failure names the case.
void checkSameBits(const ImageF64& img, int outH, int outW) {
  CAPTURE(std::to_string(img.width) + "x" + std::to_string(img.height) + "x" + std::to_string(img.channels) + " -> " +
          std::to_string(outW) + "x" + std::to_string(outH));
  const cv::Mat src(img.height, img.width, CV_64FC(img.channels), const_cast<double*>(img.values.data()));
  cv::Mat expected;
  cv::resize(src, expected, cv::Size(outW, outH), 0, 0, cv::INTER_CUBIC);
  REQUIRE(expected.isContinuous());
  const ImageF64 ours = resizeCubic(img, outH, outW);
  REQUIRE(ours.values.size() == expected.total() * img.channels);
  CHECK(std::memcmp(ours.values.data(), expected.ptr<double>(), ours.values.size() * sizeof(double)) == 0);
}

}  // namespace

TEST_CASE("cubic resize equals cv::resize INTER_CUBIC bit for bit on random sizes, up and down") {
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> size(1, 160), channels(1, 4), kind(0, 2);
  for (int i = 0; i < 400; ++i) {
    const ImageF64 img = randomImage(rng, size(rng), size(rng), channels(rng), static_cast<Values>(kind(rng)));
    checkSameBits(img, size(rng), size(rng));
  }
}

TEST_CASE("cubic resize equals cv::resize at the edges: 1-pixel images and sides, one side kept, large factors") {
  std::mt19937 rng(7);
  const std::vector<std::pair<std::pair<int, int>, std::pair<int, int>>> cases = {
      {{1, 1}, {1, 2}},     {{1, 1}, {5, 3}},     {{1, 9}, {1, 4}},     {{9, 1}, {20, 1}},    {{1, 30}, {7, 61}},
      {{2, 2}, {1, 1}},     {{3, 2}, {2, 3}},     {{40, 30}, {40, 31}}, {{40, 30}, {39, 30}}, {{8, 8}, {16, 16}},
      {{16, 16}, {8, 8}},   {{10, 10}, {30, 30}}, {{300, 7}, {3, 2}},   {{5, 4}, {400, 3}},   {{37, 37}, {518, 518}},
      {{600, 600}, {2, 2}}, {{64, 48}, {48, 64}}};
  for (const auto& [in, out] : cases)
    for (Values kind : {Values::UnitRange, Values::Overshooting, Values::SignedZeros})
      checkSameBits(randomImage(rng, in.first, in.second, 3, kind), out.first, out.second);
}

TEST_CASE("cubic resize equals cv::resize at the sizes DAv2 resizes to: short side 518, multiples of 14") {
  std::mt19937 rng(3);
  // VGA, KITTI, Middlebury Q/H/F-ish, HD, a square already 518 (copied), portrait, a thin strip
  for (const auto& [h, w] : std::vector<std::pair<int, int>>{{480, 640},
                                                             {375, 1242},
                                                             {500, 741},
                                                             {994, 1482},
                                                             {1988, 2964},
                                                             {720, 1280},
                                                             {518, 518},
                                                             {640, 480},
                                                             {100, 3000},
                                                             {23, 37}}) {
    const auto [nh, nw] = dav2NetworkSize(h, w, 518);
    checkSameBits(randomImage(rng, h, w, 3, Values::UnitRange), static_cast<int>(nh), static_cast<int>(nw));
  }
}

TEST_CASE("cubic resize names the sizes it refuses") {
  const ImageF64 img{2, 3, 1, std::vector<double>(6)};
  CHECK_THROWS_WITH_AS(resizeCubic(img, 0, 4), "cubic resize from 3x2x1 to 4x0: every size must be positive", Error);
  const ImageF64 shortOne{2, 3, 3, std::vector<double>(17)};
  CHECK_THROWS_WITH_AS(resizeCubic(shortOne, 4, 4), "cubic resize: a 3x2x3 image holds 18 values, got 17", Error);
}
