// ConvTranspose2d (phase-decomposed implicit GEMM) against the C++ reference: the layers of
// DAv2 (k4 s4, k2 s2) and IGEV (k4 s2 p1), plus uneven phases, output padding and phases
// without taps. Exact-arithmetic inputs bit for bit; random inputs within the tolerance rule
// and, on lavapipe, bit for bit too (same sum order, no fused multiply-add).
#include <doctest/doctest.h>

#include "ops/ops.hpp"
#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

struct ConvTCase {
  const char* name;
  Shape x;
  int cout, kh, kw;
  ConvTranspose2dParams p;
  ActivationSpec act;
  bool bias;
};

const ConvTCase kCases[] = {
    {"k4 s4 p0 (DAv2 resize 0)", {1, 12, 5, 7}, 10, 4, 4, {.strideH = 4, .strideW = 4}, {}, true},
    {"k2 s2 p0 (DAv2 resize 1)", {1, 16, 6, 5}, 20, 2, 2, {.strideH = 2, .strideW = 2}, {Activation::ReLU}, true},
    {"k4 s2 p1 (IGEV neck)",
     {1, 8, 7, 9},
     6,
     4,
     4,
     {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1},
     {Activation::LeakyReLU, 0.01f},
     false},
    {"k4 s2 p1, 9 outputs (IGEV spx)",
     {2, 16, 10, 12},
     9,
     4,
     4,
     {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1},
     {},
     true},
    {"k3 s2 p1 output pad 1 (phases with 2 and 1 taps)",
     {2, 5, 4, 6},
     7,
     3,
     3,
     {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1, .outputPadH = 1, .outputPadW = 1},
     {},
     true},
    {"k3 s1 p1 (a flipped 3x3 conv)", {1, 4, 5, 5}, 4, 3, 3, {.padH = 1, .padW = 1}, {Activation::ReLU6}, true},
    {"k1 s2 (phases without taps give the bias)",
     {1, 4, 3, 3},
     4,
     1,
     1,
     {.strideH = 2, .strideW = 2, .outputPadH = 1, .outputPadW = 1},
     {},
     true},
    {"k5x3 s3x2 p2x1 asymmetric", {1, 6, 4, 5}, 5, 5, 3, {.strideH = 3, .strideW = 2, .padH = 2, .padW = 1}, {}, true},
    {"k4 s2 p2, output shrinks at the border",
     {1, 3, 3, 4},
     8,
     4,
     4,
     {.strideH = 2, .strideW = 2, .padH = 2, .padW = 2},
     {},
     true},
    {"k2 s2, 130 outputs", {1, 8, 3, 4}, 130, 2, 2, {.strideH = 2, .strideW = 2}, {}, true},
    {"k2 s2, single pixel, 1 input channel", {1, 1, 1, 1}, 3, 2, 2, {.strideH = 2, .strideW = 2}, {}, true},
};

Shape weightShape(const ConvTCase& c) { return {c.x.c, c.cout, c.kh, c.kw}; }

struct Run {
  HostTensor y, probe;
};

Graph buildGraph(const ConvTCase& c, const HostTensor& w, const HostTensor& b) {
  Graph g;
  std::optional<TensorRef> tb;
  if (c.bias) tb = g.constant("b", b);
  auto y = g.convTranspose2d(g.input("x", c.x), g.constant("w", w), tb, c.p, c.act);
  g.output("y", y);
  g.output("probe", paddingProbe(g, y, "probe"));
  return g;
}

Run runConvT(const ConvTCase& c, const HostTensor& x, const HostTensor& w, const HostTensor& b) {
  Executor exec(context(), buildGraph(c, w, b), poisoned());
  auto out = exec.run({{"x", x}});
  return {out.at("y"), out.at("probe")};
}

HostTensor reference(const ConvTCase& c, const HostTensor& x, const HostTensor& w, const HostTensor& b) {
  return cogstereo::ops::referenceConvTranspose2d(x, w, c.bias ? &b : nullptr, c.p, c.act);
}

}  // namespace

TEST_CASE("conv_transpose2d on exact-arithmetic inputs equals the reference bit for bit") {
  for (const ConvTCase& c : kCases) {
    const std::string name = c.name;
    CAPTURE(name);
    const HostTensor x = exactTensor(c.x, 1), w = exactTensor(weightShape(c), 2), b = exactTensor({1, c.cout, 1, 1}, 3);
    const Run r = runConvT(c, x, w, b);
    CHECK(mismatches(r.y, reference(c, x, w, b)) == 0);
    CHECK(allFinite(r.probe));
  }
}

TEST_CASE("conv_transpose2d on random inputs matches the reference") {
  for (const ConvTCase& c : kCases) {
    const std::string name = c.name;
    CAPTURE(name);
    const HostTensor x = randomTensor(c.x, 4), w = randomTensor(weightShape(c), 5, -0.5f, 0.5f);
    const HostTensor b = randomTensor({1, c.cout, 1, 1}, 6);
    const HostTensor y = runConvT(c, x, w, b).y, r = reference(c, x, w, b);
    const Comparison cmp = compare(y, r, {1e-5, 1e-5});
    CHECK_MESSAGE(cmp.violations == 0, cmp.str());
    if (isLavapipe()) CHECK(mismatches(y, r) == 0);
  }
}

TEST_CASE("conv_transpose2d reports 2 x the multiply-adds of the taps that land in the output") {
  const DeviceInfo& dev = context().device();
  auto flops = [&](const ConvTCase& c) {
    const Graph g = buildGraph(c, HostTensor(weightShape(c)), HostTensor({1, c.cout, 1, 1}));
    return cogstereo::ops::planNode(g, 0, {&dev, false}).flops;
  };
  // Non-overlapping k4 s4: every input pixel meets all 16 taps.
  CHECK(flops(kCases[0]) == 2.0 * 12 * 10 * 5 * 7 * 16);
  // k4 s2 p1 on 7x9: per axis, taps landing inside the output = 4 * in - 2 (one lost at each border).
  CHECK(flops(kCases[2]) == 2.0 * 8 * 6 * (4 * 7 - 2) * (4 * 9 - 2));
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
