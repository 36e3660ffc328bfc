// Disparity regression (softmax over the depth, expected bin) against the C++ reference on
// NaN-poisoned memory. exp differs by an ulp or two between lavapipe and libm, so this is a
// tolerance check: 1e-4 px absolute on disparities up to 47.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

struct Run {
  HostTensor disparity, probe;
};

Run runRegression(const HostTensor& logits) {
  Graph g;
  auto y = g.disparityRegression(g.input("logits", logits.shape));
  g.output("y", y);
  g.output("probe", paddingProbe(g, y, "probe"));
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"logits", logits}});
  return {out.at("y"), out.at("probe")};
}

Shape volume(int64_t n, int64_t d, int64_t h, int64_t w) {
  Shape s{n, 1, h, w};
  s.d = d;
  return s;
}

}  // namespace

TEST_CASE("disparity regression matches the reference: IGEV's 48 bins, batch 2, odd sizes, large logits") {
  struct Case {
    const char* name;
    Shape logits;
    float lo, hi;
  };
  const Case cases[] = {
      {"IGEV 48 bins at 30x40", volume(1, 48, 30, 40), -4.0f, 4.0f},
      {"batch 2, 13 bins, 5x7", volume(2, 13, 5, 7), -2.0f, 2.0f},
      {"logits around 300: the max is subtracted", volume(1, 48, 3, 5), 290.0f, 310.0f},
      {"logits around -500", volume(1, 9, 2, 3), -510.0f, -490.0f},
      {"2 bins, 1x1", volume(1, 2, 1, 1), -1.0f, 1.0f},
  };
  for (const Case& c : cases) {
    const std::string name = c.name;
    CAPTURE(name);
    const HostTensor logits = randomTensor(c.logits, 3, c.lo, c.hi);
    const Run r = runRegression(logits);
    const Comparison cmp = compare(r.disparity, cogstereo::ops::referenceDisparityRegression(logits), {1e-4, 1e-5});
    CHECK_MESSAGE(cmp.violations == 0, cmp.str());
    CHECK(allFinite(r.probe));
  }
}

TEST_CASE("disparity regression: one dominant bin gives its index, one bin gives 0, equal logits the mean bin") {
  HostTensor peaked(volume(1, 16, 2, 3), 0.0f);
  for (int64_t y = 0; y < 2; ++y)
    for (int64_t x = 0; x < 3; ++x) peaked.at(0, 0, 3 * y + x + 1, y, x) = 60.0f;
  const HostTensor got = runRegression(peaked).disparity;
  for (int64_t y = 0; y < 2; ++y)
    for (int64_t x = 0; x < 3; ++x) CHECK(got.at(0, 0, y, x) == doctest::Approx(3 * y + x + 1).epsilon(1e-6));
  CHECK(mismatches(runRegression(HostTensor(volume(1, 1, 2, 2), 5.0f)).disparity, HostTensor({1, 1, 2, 2}, 0.0f)) == 0);
  const HostTensor flat = runRegression(HostTensor(volume(1, 8, 1, 3), -2.0f)).disparity;
  for (float v : flat.data) CHECK(v == doctest::Approx(3.5).epsilon(1e-6));
}

TEST_CASE("disparity regression rejects logits with more than one channel") {
  Graph g;
  Shape s{1, 8, 4, 6};
  s.d = 12;
  CHECK_THROWS_WITH(g.disparityRegression(g.input("v", s), "reg_a"),
                    "reg_a: logits 1x8x12x4x6 have 8 channels; expected a one-channel volume {N, 1, D, H, W}");
}
