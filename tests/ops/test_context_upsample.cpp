// IGEV's context upsampling: its kernel cases (ops/context_upsample_cases.cpp), the GPU and the
// C++ reference against PyTorch's IGEVStereo.upsample on one small case, and the builder's checks.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

HostTensor runUpsample(const HostTensor& disp, const HostTensor& logits, float scale) {
  Graph g;
  g.output("y", g.contextUpsample(g.input("disp", disp.shape), g.input("logits", logits.shape), scale));
  Executor exec(context(), g, poisoned());
  return exec.run({{"disp", disp}, {"logits", logits}}).at("y");
}

}  // namespace

TEST_CASE("contextUpsample matches the reference on its kernel cases") { checkKernelCases(OpKind::ContextUpsample); }

TEST_CASE("contextUpsample matches PyTorch's IGEVStereo.upsample on a small case") {
  // Inputs as in tests/tools/make_op_goldens.py: x[i] = ((i * 37) % 101 - 50) / 7.
  std::vector<float> pattern(6 + 9 * 8 * 12);
  for (size_t i = 0; i < pattern.size(); ++i)
    pattern[i] = static_cast<float>(static_cast<int>(i * 37 % 101) - 50) / 7.0f;
  const HostTensor disp({1, 1, 2, 3}, std::vector<float>(pattern.begin(), pattern.begin() + 6));
  const HostTensor logits({1, 9, 8, 12}, std::vector<float>(pattern.begin() + 6, pattern.end()));
  const HostTensor expected({1, 1, 8, 12}, std::vector<float>{
#include "data/context_upsample_golden.inc"
                                           });
  const HostTensor got = runUpsample(disp, logits, 4.0f);
  const Comparison c = compare(got, expected, {1e-5, 2e-6});  // |disp * 4| reaches 28 here
  CHECK_MESSAGE(c.violations == 0, c.str());
  // The reference sums in PyTorch's order; only exp (libm vs. PyTorch's vectorised one) differs.
  const Comparison r = compare(cogstereo::ops::referenceContextUpsample(disp, logits, 4.0f), expected, {1e-5, 2e-6});
  CHECK_MESSAGE(r.violations == 0, r.str());
}

TEST_CASE("contextUpsample rejects logits that are not 9 channels at an integer, equal factor") {
  Graph g;
  auto disp = g.input("disp", {1, 1, 4, 5});
  auto twoCh = g.input("two", {1, 2, 4, 5});
  auto eight = g.input("eight", {1, 8, 16, 20});
  auto frac = g.input("frac", {1, 9, 10, 20});
  auto unequal = g.input("unequal", {1, 9, 8, 20});
  auto batch = g.input("batch", {2, 9, 16, 20});
  CHECK_THROWS_WITH(g.contextUpsample(twoCh, eight, 4.0f, "up_a"), "up_a: disp 1x2x4x5 must have 1 channel");
  CHECK_THROWS_WITH(g.contextUpsample(disp, eight, 4.0f, "up_b"), "up_b: logits 1x8x16x20 must have 9 channels");
  CHECK_THROWS_WITH(g.contextUpsample(disp, frac, 4.0f, "up_c"),
                    "up_c: logits 1x9x10x20 must be an integer multiple f of disp 1x1x4x5, the same f on both axes");
  CHECK_THROWS_WITH(g.contextUpsample(disp, unequal, 4.0f, "up_d"),
                    "up_d: logits 1x9x8x20 must be an integer multiple f of disp 1x1x4x5, the same f on both axes");
  CHECK_THROWS_WITH(g.contextUpsample(disp, batch, 4.0f, "up_e"),
                    "up_e: logits 2x9x16x20 and disp 1x1x4x5 differ in batch");
  CHECK(g.shape(g.contextUpsample(disp, g.input("ok", {1, 9, 16, 20}), 4.0f)) == Shape{1, 1, 16, 20});
}

TEST_CASE("convexUpsample rejects a mask that is not 9*f*f channels at the disparity's size") {
  Graph g;
  auto disp = g.input("disp", {1, 1, 4, 5});
  CHECK_THROWS_WITH(g.convexUpsample(g.input("two", {1, 2, 4, 5}), g.input("m0", {1, 144, 4, 5}), 4, 4.0f, "cu_a"),
                    "cu_a: disp 1x2x4x5 must have 1 channel");
  CHECK_THROWS_WITH(g.convexUpsample(disp, g.input("m1", {1, 144, 4, 5}), 0, 4.0f, "cu_b"),
                    "cu_b: factor must be at least 1, got 0");
  CHECK_THROWS_WITH(
      g.convexUpsample(disp, g.input("m2", {1, 576, 4, 5}), 4, 4.0f, "cu_c"),
      "cu_c: mask 1x576x4x5 does not fit disp 1x1x4x5 at factor 4; expected {N, 9*f*f, h, w} = 1x144x4x5");
  CHECK_THROWS_WITH(
      g.convexUpsample(disp, g.input("m3", {1, 144, 8, 10}), 4, 4.0f, "cu_d"),
      "cu_d: mask 1x144x8x10 does not fit disp 1x1x4x5 at factor 4; expected {N, 9*f*f, h, w} = 1x144x4x5");
  CHECK(g.shape(g.convexUpsample(disp, g.input("ok", {1, 576, 4, 5}), 8, 8.0f)) == Shape{1, 1, 32, 40});
}
