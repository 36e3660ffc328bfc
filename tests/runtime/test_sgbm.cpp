// The StereoSGBM baseline: right disparities on a textured pair with a known shift, holes filled
// from the background, and clear errors (tests/cli/test_cli_sgbm.cpp runs it through the command).
#include <doctest/doctest.h>

#include <cmath>
#include <random>

#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"
#include "cogstereo/io.hpp"

using namespace cogstereo;

namespace {

// A random-dot pair: a far background shifted by `far` px and, in front of it, a square shifted by
// `near` px (the right view sees x_r = x - d).
struct Pair {
  Image8 left, right;
  HostTensor truth;
};

Pair randomDotPair(int w, int h, int far, int near) {
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> grey(0, 255);
  std::vector<unsigned char> back(static_cast<size_t>(w + 64) * h), front(back.size());
  for (auto& v : back) v = static_cast<unsigned char>(grey(rng));
  for (auto& v : front) v = static_cast<unsigned char>(grey(rng));
  auto inSquare = [&](int x, int y) { return x >= w / 3 && x < 2 * w / 3 && y >= h / 4 && y < 3 * h / 4; };
  Pair p{{h, w, std::vector<unsigned char>(static_cast<size_t>(w) * h * 3)},
         {h, w, std::vector<unsigned char>(static_cast<size_t>(w) * h * 3)},
         HostTensor(Shape{1, 1, h, w})};
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      // Left view: texture coordinates are left-image abscissas; right pixel x shows left x + d.
      const bool sq = inSquare(x, y);
      const unsigned char l = sq ? front[y * (w + 64) + x] : back[y * (w + 64) + x];
      const bool sqRight = inSquare(x + near, y);
      const unsigned char r = sqRight ? front[y * (w + 64) + x + near] : back[y * (w + 64) + x + far];
      for (int c = 0; c < 3; ++c) {
        p.left.bgr[(static_cast<size_t>(y) * w + x) * 3 + c] = l;
        p.right.bgr[(static_cast<size_t>(y) * w + x) * 3 + c] = r;
      }
      p.truth.at(0, 0, y, x) = static_cast<float>(sq ? near : far);
    }
  return p;
}

}  // namespace

TEST_CASE("sgbm finds a random-dot pair's two disparities and fills what it cannot match") {
  // SGBM matches nothing in the first 64 (numDisparities) columns: the square sits right of them.
  const Pair p = randomDotPair(256, 96, 6, 20);
  const HostTensor d = sgbmDisparity(p.left, p.right);
  REQUIRE(d.shape == p.truth.shape);
  int64_t good = 0, counted = 0;
  for (int y = 4; y < 92; ++y)
    for (int x = 64; x < 252; ++x) {
      ++counted;
      good += std::abs(d.at(0, 0, y, x) - p.truth.at(0, 0, y, x)) <= 1.0f;
    }
  CHECK(static_cast<double>(good) / counted > 0.95);
  for (float v : d.data) CHECK(v >= 0.0f);  // every unmatched pixel was filled
  // Left of the square (x from 85), the background the right view cannot see (x - 6 inside the
  // square's right-view span, which starts at 65): filled from the background.
  int64_t background = 0, occluded = 0;
  for (int y = 30; y < 66; ++y)
    for (int x = 74; x < 82; ++x) {
      ++occluded;
      background += std::abs(d.at(0, 0, y, x) - 6.0f) <= 1.0f;
    }
  CHECK(static_cast<double>(background) / occluded > 0.8);
}

TEST_CASE("sgbm rejects mismatched images and a disparity count that is not a multiple of 16") {
  const Pair a = randomDotPair(64, 48, 2, 4), b = randomDotPair(60, 48, 2, 4);
  CHECK_THROWS_WITH_AS(sgbmDisparity(a.left, b.right), doctest::Contains("the images are 64x48 and 60x48"), Error);
  CHECK_THROWS_WITH_AS(sgbmDisparity(a.left, a.right, {.numDisparities = 40}),
                       doctest::Contains("numDisparities is 40, expected a positive multiple of 16"), Error);
}
