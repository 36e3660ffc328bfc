// LayerNorm against the C++ reference (statistics in double): token matrices of DINOv2's
// widths and images, channel counts with padding lanes, and large-mean inputs where a
// single-pass fp32 variance would cancel catastrophically.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

struct Run {
  HostTensor y, probe;
};

Run runLayerNorm(const HostTensor& x, const HostTensor& gamma, const HostTensor& beta, float eps) {
  Graph g;
  auto y = g.layerNorm(g.input("x", x.shape), g.constant("gamma", gamma), g.constant("beta", beta), eps);
  g.output("y", y);
  g.output("probe", paddingProbe(g, y, "probe"));
  Executor exec(context(), g, poisoned());
  auto out = exec.run({{"x", x}});
  return {out.at("y"), out.at("probe")};
}

struct LnCase {
  const char* name;
  Shape x;
  float lo, hi;  // input range
};

// U(m - sqrt 3, m + sqrt 3) has mean m and standard deviation 1.
const LnCase kCases[] = {
    {"ViT-S tokens", {1, 384, 1, 37}, -1.0f, 1.0f},
    {"ViT-L tokens", {1, 1024, 1, 21}, -3.0f, 3.0f},
    {"ViT-B tokens, batch 2", {2, 768, 1, 9}, -1.0f, 1.0f},
    {"image, 5 channels", {1, 5, 6, 7}, -2.0f, 2.0f},
    {"image, 130 channels, batch 2", {2, 130, 3, 5}, -1.0f, 1.0f},
    {"3 channels", {1, 3, 1, 11}, -1.0f, 1.0f},
    {"mean 100, std 1, C 1024", {1, 1024, 1, 19}, 100.0f - 1.7320508f, 100.0f + 1.7320508f},
    {"mean 100, std 1, C 384", {1, 384, 1, 19}, 100.0f - 1.7320508f, 100.0f + 1.7320508f},
    {"mean -3000, std 1, C 1024", {1, 1024, 1, 7}, -3000.0f - 1.7320508f, -3000.0f + 1.7320508f},
};

}  // namespace

TEST_CASE("layer norm matches the double-precision reference, large means included") {
  for (const LnCase& c : kCases) {
    const std::string name = c.name;
    CAPTURE(name);
    const HostTensor x = randomTensor(c.x, 1, c.lo, c.hi);
    const HostTensor gamma = randomTensor({1, c.x.c, 1, 1}, 2, 0.5f, 1.5f), beta = randomTensor({1, c.x.c, 1, 1}, 3);
    const Run r = runLayerNorm(x, gamma, beta, 1e-6f);
    const Comparison cmp = compare(r.y, cogstereo::ops::referenceLayerNorm(x, gamma, beta, 1e-6f), {1e-5, 1e-5});
    CHECK_MESSAGE(cmp.violations == 0, cmp.str());
    CHECK(allFinite(r.probe));
  }
}

TEST_CASE("layer norm of a constant row gives beta, and eps is honoured") {
  const Shape s{1, 8, 1, 3};
  HostTensor x(s, 7.25f);
  const HostTensor gamma = randomTensor({1, 8, 1, 1}, 4), beta = randomTensor({1, 8, 1, 1}, 5);
  CHECK(mismatches(runLayerNorm(x, gamma, beta, 1e-6f).y, cogstereo::ops::referenceLayerNorm(x, gamma, beta, 1e-6f)) ==
        0);
  // A variance comparable to eps: the result depends on eps through the reference's formula.
  const HostTensor small = randomTensor(s, 6, -1e-3f, 1e-3f);
  const Comparison cmp = compare(runLayerNorm(small, gamma, beta, 1e-6f).y,
                                 cogstereo::ops::referenceLayerNorm(small, gamma, beta, 1e-6f), {1e-5, 1e-5});
  CHECK_MESSAGE(cmp.violations == 0, cmp.str());
}

TEST_CASE("layer norm is deterministic: two runs give the same bits") {
  const HostTensor x = randomTensor({1, 384, 1, 50}, 7);
  const HostTensor gamma = randomTensor({1, 384, 1, 1}, 8), beta = randomTensor({1, 384, 1, 1}, 9);
  CHECK(sameBits(runLayerNorm(x, gamma, beta, 1e-6f).y, runLayerNorm(x, gamma, beta, 1e-6f).y));
}

TEST_CASE("layer norm rejects wrong gamma, beta and eps with a clear message") {
  Graph g;
  auto x = g.input("x", {1, 16, 1, 5});
  auto good = g.constant("good", HostTensor({1, 16, 1, 1}));
  auto wrong = g.constant("wrong", HostTensor({1, 15, 1, 1}));
  auto notConstant = g.input("beta_in", {1, 16, 1, 1});
  CHECK_THROWS_WITH(g.layerNorm(x, wrong, good, 1e-6f, "ln_a"), "ln_a: gamma 1x15x1x1, expected 1x16x1x1");
  CHECK_THROWS_WITH(g.layerNorm(x, good, wrong, 1e-6f, "ln_b"), "ln_b: beta 1x15x1x1, expected 1x16x1x1");
  CHECK_THROWS_WITH(g.layerNorm(x, good, notConstant, 1e-6f, "ln_c"),
                    "ln_c: beta must be a constant; 'beta_in' is not");
  CHECK_THROWS_WITH(g.layerNorm(x, good, good, 0.0f, "ln_d"), "ln_d: eps must be positive");
}
