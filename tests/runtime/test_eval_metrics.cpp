// Disparity metrics on small cases computed by hand.
#include <doctest/doctest.h>

#include <cmath>
#include <limits>

#include "cogstereo/error.hpp"
#include "cogstereo/eval.hpp"

using namespace cogstereo;

namespace {

const float kInf = std::numeric_limits<float>::infinity();
const float kNan = std::numeric_limits<float>::quiet_NaN();

// 3x3 ground truth with one invalid pixel; the prediction's errors are
//   0.4  1.5   -        (gt 10, 20, inf)
//   3.5  2.5  60        (gt 40, 50, 60; the last prediction is NaN, counted as 0)
//   4   11    0.5       (gt 100, 200, 8: 4 px is under 5% of 100, 11 px over 5% of 200)
const HostTensor kGt(Shape{1, 1, 3, 3}, {10, 20, kInf, 40, 50, 60, 100, 200, 8});
const HostTensor kPred(Shape{1, 1, 3, 3}, {10.4f, 21.5f, 7, 43.5f, 52.5f, kNan, 104, 211, 8.5f});
const HostTensor kMask(Shape{1, 1, 3, 3}, {255, 255, 255, 128, 128, 0, 255, 128, 255});

void checkMetrics(const DisparityMetrics& m, int64_t pixels, double epe, double b05, double b1, double b2, double b3,
                  double d1) {
  CHECK(m.pixels == pixels);
  CHECK(m.epe == doctest::Approx(epe).epsilon(1e-6));
  CHECK(m.bad05 == doctest::Approx(b05));
  CHECK(m.bad1 == doctest::Approx(b1));
  CHECK(m.bad2 == doctest::Approx(b2));
  CHECK(m.bad3 == doctest::Approx(b3));
  CHECK(m.d1 == doctest::Approx(d1));
}

}  // namespace

TEST_CASE("disparity metrics over every valid pixel, without a mask") {
  // 8 valid pixels, errors 0.4 1.5 3.5 2.5 60 4 11 0.5 (sum 83.4); 0.5 is not "> 0.5".
  checkMetrics(evaluateDisparity(kPred, kGt, nullptr, EvalRegion::All), 8, 83.4 / 8, 75.0, 75.0, 62.5, 50.0, 37.5);
}

TEST_CASE("disparity metrics by region of a Middlebury-style mask") {
  // all: every pixel with ground truth, whatever the mask says.
  checkMetrics(evaluateDisparity(kPred, kGt, &kMask, EvalRegion::All), 8, 83.4 / 8, 75.0, 75.0, 62.5, 50.0, 37.5);
  // noc (255): errors 0.4 1.5 4 0.5; the inf ground truth under 255 is not counted.
  checkMetrics(evaluateDisparity(kPred, kGt, &kMask, EvalRegion::NonOccluded), 4, 1.6, 50.0, 50.0, 25.0, 25.0, 0.0);
  // occ (not 255, the 0 with ground truth too): errors 3.5 (gt 40) 2.5 (gt 50) 60 (gt 60) 11 (gt 200).
  checkMetrics(evaluateDisparity(kPred, kGt, &kMask, EvalRegion::Occluded), 4, 77.0 / 4, 100.0, 100.0, 100.0, 75.0,
               75.0);
  const SceneMetrics s = evaluateScene(kPred, kGt, kMask);
  REQUIRE(s.nonOccluded);
  REQUIRE(s.occluded);
  CHECK(s.all.pixels == 8);
  CHECK(s.nonOccluded->pixels == 4);
  CHECK(s.occluded->pixels == 4);
  const SceneMetrics noMask = evaluateScene(kPred, kGt, std::nullopt);
  CHECK(noMask.all.pixels == 8);
  CHECK(!noMask.nonOccluded);
}

TEST_CASE("an empty region gives NaN metrics, and the mean leaves it out") {
  const HostTensor allOcc(Shape{1, 1, 3, 3}, 128.0f);
  const DisparityMetrics empty = evaluateDisparity(kPred, kGt, &allOcc, EvalRegion::NonOccluded);
  CHECK(empty.pixels == 0);
  CHECK(std::isnan(empty.epe));
  CHECK(std::isnan(empty.d1));
  DisparityMetrics a, b;
  a.pixels = 10;
  a.epe = 1.0;
  a.bad05 = 10;
  a.bad1 = 8;
  a.bad2 = 6;
  a.bad3 = 4;
  a.d1 = 2;
  b.pixels = 30;
  b.epe = 3.0;
  b.bad05 = 20;
  b.bad1 = 18;
  b.bad2 = 16;
  b.bad3 = 14;
  b.d1 = 12;
  // The mean of the scenes' figures (each scene weighs the same), pixels summed.
  checkMetrics(meanMetrics({a, empty, b}), 40, 2.0, 15.0, 13.0, 11.0, 9.0, 7.0);
  CHECK(std::isnan(meanMetrics({empty}).epe));
}

TEST_CASE("disparity metrics reject maps of different sizes and a region without a mask") {
  const HostTensor small(Shape{1, 1, 2, 3}, 1.0f);
  CHECK_THROWS_WITH(evaluateDisparity(kPred, small, nullptr, EvalRegion::All),
                    "the ground truth is 3x2 but the prediction 3x3");
  CHECK_THROWS_WITH(evaluateDisparity(kPred, kGt, &small, EvalRegion::All), "the mask is 3x2 but the prediction 3x3");
  CHECK_THROWS_WITH(evaluateDisparity(kPred, kGt, nullptr, EvalRegion::Occluded),
                    "the non-occluded and occluded regions need a mask");
  CHECK_THROWS_WITH(evaluateDisparity(HostTensor(Shape{1, 2, 3, 3}), kGt, nullptr, EvalRegion::All),
                    "the prediction must be a 1x1xHxW map, got 1x2x3x3");
}
