// Disparity regression (softmax over the depth, expected bin): its kernel cases
// (ops/disparity_regression_cases.cpp), a dominant bin, one bin and equal logits, and the
// builder's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

namespace {

HostTensor runRegression(const HostTensor& logits) {
  Graph g;
  g.output("y", g.disparityRegression(g.input("logits", logits.shape)));
  Executor exec(context(), g, poisoned());
  return exec.run({{"logits", logits}}).at("y");
}

Shape volume(int64_t n, int64_t d, int64_t h, int64_t w) {
  Shape s{n, 1, h, w};
  s.d = d;
  return s;
}

}  // namespace

TEST_CASE("disparity regression matches the reference on its kernel cases") {
  checkKernelCases(OpKind::DisparityRegression);
}

TEST_CASE("disparity regression: one dominant bin gives its index, one bin gives 0, equal logits the mean bin") {
  HostTensor peaked(volume(1, 16, 2, 3), 0.0f);
  for (int64_t y = 0; y < 2; ++y)
    for (int64_t x = 0; x < 3; ++x) peaked.at(0, 0, 3 * y + x + 1, y, x) = 60.0f;
  const HostTensor got = runRegression(peaked);
  for (int64_t y = 0; y < 2; ++y)
    for (int64_t x = 0; x < 3; ++x) CHECK(got.at(0, 0, y, x) == doctest::Approx(3 * y + x + 1).epsilon(1e-6));
  CHECK(mismatches(runRegression(HostTensor(volume(1, 1, 2, 2), 5.0f)), HostTensor({1, 1, 2, 2}, 0.0f)) == 0);
  const HostTensor flat = runRegression(HostTensor(volume(1, 8, 1, 3), -2.0f));
  for (float v : flat.data) CHECK(v == doctest::Approx(3.5).epsilon(1e-6));
}

TEST_CASE("disparity regression rejects logits with more than one channel") {
  Graph g;
  Shape s{1, 8, 4, 6};
  s.d = 12;
  CHECK_THROWS_WITH(g.disparityRegression(g.input("v", s), "reg_a"),
                    "reg_a: logits 1x8x12x4x6 have 8 channels; expected a one-channel volume {N, 1, D, H, W}");
}
