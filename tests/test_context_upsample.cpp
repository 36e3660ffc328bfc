// IGEV's context upsampling against the C++ reference (shader exp differs from the C library's
// by a few ULP, so a tolerance), bit for bit where every exp is exact (one-hot and flat
// logits), and against PyTorch's IGEVStereo.upsample on one small case.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

// A few ULP of exp in each of 9 weights, times |scale * disp| <= 4.
constexpr Tolerance kTolerance{2e-6, 2e-6};

HostTensor runUpsample(const HostTensor& disp, const HostTensor& logits, float scale) {
  Graph g;
  auto y = g.contextUpsample(g.input("disp", disp.shape), g.input("logits", logits.shape), scale);
  g.output("y", y);
  g.output("probe", paddingProbe(g, y, "probe"));
  Executor exec(context(), g, poisoned());
  const auto out = exec.run({{"disp", disp}, {"logits", logits}});
  CHECK(allFinite(out.at("probe")));
  return out.at("y");
}

void checkUpsample(int64_t n, int64_t h, int64_t w, int64_t f, float scale) {
  CAPTURE(n);
  CAPTURE(h);
  CAPTURE(w);
  CAPTURE(f);
  const HostTensor disp = randomTensor({n, 1, h, w}, 11);
  const HostTensor logits = randomTensor({n, 9, f * h, f * w}, 12, -6.0f, 6.0f);
  const Comparison c = compare(runUpsample(disp, logits, scale),
                               cogstereo::ops::referenceContextUpsample(disp, logits, scale), kTolerance);
  CHECK_MESSAGE(c.violations == 0, c.str());
}

}  // namespace

TEST_CASE("contextUpsample matches the reference within exp's rounding") {
  checkUpsample(1, 16, 24, 4, 4.0f);  // IGEV at 64x96
  checkUpsample(2, 3, 5, 4, 4.0f);    // batch 2, odd sizes
  checkUpsample(1, 5, 3, 2, 1.5f);    // factor 2, another scale
  checkUpsample(1, 1, 1, 3, 4.0f);    // a single pixel: every window tap but the centre is outside
  checkUpsample(1, 4, 4, 1, 4.0f);    // factor 1
}

TEST_CASE("contextUpsample picks each window tap exactly: one-hot and flat logits, bit for bit") {
  // One-hot: tap k gets 0, the others -200, whose exp is 0 in fp32, so the weight is exactly 1
  // and the output is scale * disp at that tap (or 0 outside). Flat: every weight 1/9.
  const int64_t n = 2, h = 3, w = 5, f = 4;
  const HostTensor disp = randomTensor({n, 1, h, w}, 21);
  HostTensor oneHot({n, 9, f * h, f * w}, -200.0f);
  for (int64_t b = 0; b < n; ++b)
    for (int64_t y = 0; y < f * h; ++y)
      for (int64_t x = 0; x < f * w; ++x) oneHot.at(b, (y * 7 + x * 3 + b) % 9, y, x) = 0.0f;
  const HostTensor flat({n, 9, f * h, f * w}, 0.5f);
  for (const HostTensor* logits : std::initializer_list<const HostTensor*>{&oneHot, &flat})
    CHECK(mismatches(runUpsample(disp, *logits, 4.0f), cogstereo::ops::referenceContextUpsample(disp, *logits, 4.0f)) ==
          0);
}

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
