// LayerNorm: its kernel cases (ops/layer_norm_cases.cpp: DINOv2's token widths, images, padding
// lanes, large means, eps, a constant row), determinism across runs, and the builder's checks.
#include <doctest/doctest.h>

#include "test_util.hpp"

using namespace testutil;

namespace {

HostTensor runLayerNorm(const HostTensor& x, const HostTensor& gamma, const HostTensor& beta, float eps) {
  Graph g;
  g.output("y", g.layerNorm(g.input("x", x.shape), g.constant("gamma", gamma), g.constant("beta", beta), eps));
  Executor exec(context(), g, poisoned());
  return exec.run({{"x", x}}).at("y");
}

}  // namespace

TEST_CASE("layer norm matches the reference on its kernel cases") { checkKernelCases(OpKind::LayerNorm); }

TEST_CASE("layer norm is deterministic: two runs give the same bits") {
  const HostTensor x = randomTensor({1, 384, 1, 50}, 7);
  const HostTensor gamma = randomTensor({1, 384, 1, 1}, 8), beta = randomTensor({1, 384, 1, 1}, 9);
  CHECK(sameBits(runLayerNorm(x, gamma, beta, 1e-6f), runLayerNorm(x, gamma, beta, 1e-6f)));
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
