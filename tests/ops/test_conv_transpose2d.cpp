// ConvTranspose2d: its kernel cases (ops/conv_transpose2d_cases.cpp), the FLOPs it reports,
// and the builder's checks.
#include <doctest/doctest.h>

#include "ops/ops.hpp"
#include "test_util.hpp"

using namespace testutil;

TEST_CASE("conv_transpose2d matches the reference on its kernel cases") { checkKernelCases(OpKind::ConvTranspose2d); }

TEST_CASE("conv_transpose2d reports 2 x the multiply-adds of the taps that land in the output") {
  const DeviceInfo& dev = context().device();
  auto flops = [&](Shape x, int cout, int k, ConvTranspose2dParams p) {
    Graph g;
    g.convTranspose2d(g.input("x", x), g.constant("w", HostTensor({x.c, cout, k, k})), std::nullopt, p);
    return cogstereo::ops::planNode(g, 0, {&dev, false}).flops;
  };
  // Non-overlapping k4 s4: every input pixel meets all 16 taps.
  CHECK(flops({1, 12, 5, 7}, 10, 4, {.strideH = 4, .strideW = 4}) == 2.0 * 12 * 10 * 5 * 7 * 16);
  // k4 s2 p1 on 7x9: per axis, taps landing inside the output = 4 * in - 2 (one lost at each border).
  CHECK(flops({1, 8, 7, 9}, 6, 4, {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}) ==
        2.0 * 8 * 6 * (4 * 7 - 2) * (4 * 9 - 2));
}

TEST_CASE("conv_transpose2d shape inference rejects inconsistent layers with a clear message") {
  Graph g;
  auto x = g.input("x", {1, 8, 4, 4});
  auto w = g.constant("w", HostTensor({8, 6, 4, 4}));
  auto wBad = g.constant("w_bad", HostTensor({6, 8, 4, 4}));
  CHECK_THROWS_WITH(g.convTranspose2d(x, wBad, std::nullopt, {.strideH = 2, .strideW = 2}, {}, "up_a"),
                    "up_a: weight 6x8x4x4 expects 6 input channels, input 1x8x4x4 has 8");
  auto bias = g.constant("b", HostTensor({1, 8, 1, 1}));
  CHECK_THROWS_WITH(g.convTranspose2d(x, w, bias, {.strideH = 2, .strideW = 2}, {}, "up_b"),
                    "up_b: bias 1x8x1x1, expected 1x6x1x1");
  CHECK_THROWS_WITH(g.convTranspose2d(x, w, std::nullopt, {.strideH = 0}, {}, "up_c"), "up_c: stride must be >= 1");
  CHECK_THROWS_WITH(g.convTranspose2d(x, w, std::nullopt, {.padW = -1}, {}, "up_d"), "up_d: padding must be >= 0");
  CHECK_THROWS_WITH(g.convTranspose2d(x, w, std::nullopt, {.strideH = 2, .strideW = 2, .outputPadH = 2}, {}, "up_e"),
                    "up_e: output padding must be smaller than the stride");
  auto x1 = g.input("x1", {1, 8, 1, 1});
  CHECK_THROWS_WITH(g.convTranspose2d(x1, w, std::nullopt, {.padH = 2, .padW = 2}, {}, "up_f"),
                    "up_f: the output would be 0x0");
  auto wInput = g.input("w_in", {8, 6, 4, 4});
  CHECK_THROWS_WITH(g.convTranspose2d(x, wInput, std::nullopt, {}, {}, "up_g"),
                    "up_g: the weight must be a constant (it is laid out for the kernel at compile)");
  auto bInput = g.input("b_in", {1, 6, 1, 1});
  CHECK_THROWS_WITH(g.convTranspose2d(x, w, bInput, {}, {}, "up_h"), "up_h: the bias must be a constant");
}
