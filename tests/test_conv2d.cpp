// Conv2d kernels (implicit GEMM for groups = 1, direct for grouped and depthwise) against the
// C++ reference: exact-arithmetic inputs bit for bit, random inputs within the tolerance rule
// and, on lavapipe (which never fuses multiply-add), bit for bit as well.
#include <doctest/doctest.h>

#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

struct ConvCase {
  const char* name;
  Shape x;
  int cout, kh, kw;
  Conv2dParams p;
  ActivationSpec act;
  bool bias;
};

const ConvCase kCases[] = {
    {"1x1", {1, 16, 6, 10}, 24, 1, 1, {}, {}, true},
    {"1x1 odd channels", {1, 5, 3, 7}, 7, 1, 1, {}, {}, true},
    {"1x1 128 channels, 35 pixels", {1, 20, 5, 7}, 128, 1, 1, {}, {Activation::ReLU}, true},
    {"1x1 130 channels, batch 2", {2, 12, 3, 11}, 130, 1, 1, {}, {}, true},
    {"3x3 pad 1", {1, 8, 9, 11}, 16, 3, 3, {.padH = 1, .padW = 1}, {Activation::ReLU}, true},
    {"3x3 stride 2",
     {1, 3, 15, 17},
     32,
     3,
     3,
     {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1},
     {Activation::ReLU6},
     false},
    {"3x3 dilation 2",
     {1, 12, 10, 10},
     12,
     3,
     3,
     {.padH = 2, .padW = 2, .dilationH = 2, .dilationW = 2},
     {Activation::LeakyReLU, 0.01f},
     true},
    {"7x7 stride 1 pad 3", {1, 3, 12, 14}, 20, 7, 7, {.padH = 3, .padW = 3}, {}, true},
    {"5x3 asymmetric", {2, 6, 9, 8}, 10, 5, 3, {.strideH = 1, .strideW = 2, .padH = 2, .padW = 0}, {}, true},
    {"4x4 stride 4 (patch)", {1, 3, 16, 20}, 36, 4, 4, {.strideH = 4, .strideW = 4}, {}, true},
    {"wide output 130 channels", {1, 8, 5, 6}, 130, 3, 3, {.padH = 1, .padW = 1}, {}, true},
    {"no padding, shrinks", {1, 4, 6, 6}, 8, 3, 3, {}, {Activation::ReLU}, true},
    {"depthwise 3x3", {1, 32, 9, 13}, 32, 3, 3, {.padH = 1, .padW = 1, .groups = 32}, {Activation::ReLU6}, false},
    {"depthwise 3x3 stride 2, 6 channels",
     {2, 6, 11, 9},
     6,
     3,
     3,
     {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1, .groups = 6},
     {},
     true},
    {"grouped 2", {1, 8, 7, 7}, 12, 3, 3, {.padH = 1, .padW = 1, .groups = 2}, {}, true},
    {"grouped 4, 3 in per group", {1, 12, 6, 5}, 8, 3, 3, {.padH = 1, .padW = 1, .groups = 4}, {}, true},
};

HostTensor runConv(const ConvCase& c, const HostTensor& x, const HostTensor& w, const HostTensor& b, bool shared) {
  Graph g;
  auto tx = g.input("x", x.shape);
  auto tw = g.constant("w", w);
  std::optional<TensorRef> tb;
  if (c.bias) tb = g.constant("b", b);
  g.output("y", g.conv2d(tx, tw, tb, c.p, c.act));
  CompileOptions o = poisoned();
  o.useSharedMemory = shared;
  o.winograd = false;  // Winograd rounds differently by design (test_conv2d_winograd.cpp)
  Executor exec(context(), g, o);
  return exec.run({{"x", x}}).at("y");
}

HostTensor reference(const ConvCase& c, const HostTensor& x, const HostTensor& w, const HostTensor& b) {
  return cogstereo::ops::referenceConv2d(x, w, c.bias ? &b : nullptr, c.p, c.act);
}

Shape weightShape(const ConvCase& c) { return {c.cout, c.x.c / c.p.groups, c.kh, c.kw}; }

}  // namespace

TEST_CASE("conv2d on exact-arithmetic inputs equals the reference bit for bit") {
  for (const ConvCase& c : kCases)
    for (bool shared : {false, true}) {
      CAPTURE(c.name);
      CAPTURE(shared);
      const HostTensor x = exactTensor(c.x, 1), w = exactTensor(weightShape(c), 2),
                       b = exactTensor({1, c.cout, 1, 1}, 3);
      CHECK(mismatches(runConv(c, x, w, b, shared), reference(c, x, w, b)) == 0);
    }
}

TEST_CASE("conv2d on random inputs matches the reference") {
  for (const ConvCase& c : kCases)
    for (bool shared : {false, true}) {
      CAPTURE(c.name);
      CAPTURE(shared);
      const HostTensor x = randomTensor(c.x, 4), w = randomTensor(weightShape(c), 5, -0.5f, 0.5f);
      const HostTensor b = randomTensor({1, c.cout, 1, 1}, 6);
      const HostTensor y = runConv(c, x, w, b, shared), r = reference(c, x, w, b);
      const Comparison cmp = compare(y, r, {1e-5, 1e-5});
      CHECK_MESSAGE(cmp.violations == 0, cmp.str());
      // lavapipe rounds a*b+c twice and the kernel sums in the reference's order: same bits.
      if (isLavapipe()) CHECK(mismatches(y, r) == 0);
    }
}

TEST_CASE("conv2d shape inference rejects inconsistent layers with a clear message") {
  Graph g;
  auto x = g.input("x", {1, 8, 4, 4});
  auto wBad = g.constant("w", HostTensor({16, 4, 3, 3}));
  CHECK_THROWS_WITH(g.conv2d(x, wBad, std::nullopt, {}, {}, "conv_a"),
                    doctest::Contains("conv_a: weight 16x4x3x3 expects 4 input channels, input 1x8x4x4 has 8"));
  auto w = g.constant("w2", HostTensor({16, 8, 5, 5}));
  CHECK_THROWS_WITH(g.conv2d(x, w, std::nullopt, {}, {}, "conv_b"),
                    doctest::Contains("conv_b: input 1x8x4x4 is smaller than the 5x5 kernel"));
  auto bias = g.constant("b", HostTensor({1, 15, 1, 1}));
  CHECK_THROWS_WITH(g.conv2d(x, w, bias, {.padH = 2, .padW = 2}, {}, "conv_c"),
                    doctest::Contains("conv_c: bias 1x15x1x1, expected 1x16x1x1"));
  auto w3 = g.constant("w3", HostTensor({8, 4, 3, 3}));
  CHECK_THROWS_WITH(g.conv2d(x, w3, std::nullopt, {.padH = 1, .padW = 1, .groups = 4}, {}, "conv_d"),
                    doctest::Contains("conv_d: weight 8x4x3x3 expects 16 input channels, input 1x8x4x4 has 8"));
  auto w4 = g.constant("w4", HostTensor({6, 2, 3, 3}));
  CHECK_THROWS_WITH(g.conv2d(x, w4, std::nullopt, {.padH = 1, .padW = 1, .groups = 4}, {}, "conv_f"),
                    doctest::Contains("conv_f: groups = 4 must divide input channels 8 and output channels 6"));
  CHECK_THROWS_WITH(g.conv2d(x, w, std::nullopt, {.strideH = 0}, {}, "conv_e"),
                    doctest::Contains("conv_e: stride 0x1, expected >= 1"));
}

namespace {

// conv2dAdd: the residual is a wider tensor whose channels [offset, offset + cout) are added.
struct ResidualCase {
  const char* name;
  ConvCase conv;
  int residualChannels, offset;
};

const ResidualCase kResidualCases[] = {
    {"gemm 3x3, offset 0", {"", {1, 8, 7, 9}, 10, 3, 3, {.padH = 1, .padW = 1}, {Activation::ReLU}, true}, 10, 0},
    {"gemm 3x3, offset 256 of 384",
     {"", {2, 6, 5, 6}, 126, 3, 3, {.padH = 1, .padW = 1}, {Activation::LeakyReLU, 0.125f}, true},
     384,
     256},
    {"gemm 1x1 stride 2, offset 4", {"", {1, 5, 8, 8}, 7, 1, 1, {.strideH = 2, .strideW = 2}, {}, false}, 13, 4},
    {"gemm 1x1, 130 channels at offset 4 of 136", {"", {2, 9, 4, 5}, 130, 1, 1, {}, {Activation::ReLU}, true}, 136, 4},
    {"depthwise, offset 0",
     {"", {1, 12, 6, 7}, 12, 3, 3, {.padH = 1, .padW = 1, .groups = 12}, {Activation::ReLU}, true},
     12,
     0},
    {"grouped 2, offset 256", {"", {2, 6, 5, 5}, 10, 3, 3, {.padH = 1, .padW = 1, .groups = 2}, {}, true}, 270, 256},
};

HostTensor runConvAdd(const ResidualCase& c, const HostTensor& x, const HostTensor& w, const HostTensor& b,
                      const HostTensor& r, bool shared) {
  Graph g;
  auto tx = g.input("x", x.shape);
  auto tr = g.input("r", r.shape);
  auto tw = g.constant("w", w);
  std::optional<TensorRef> tb;
  if (c.conv.bias) tb = g.constant("b", b);
  g.output("y", g.conv2dAdd(tx, tw, tb, tr, c.offset, c.conv.p, c.conv.act));
  CompileOptions o = poisoned();
  o.useSharedMemory = shared;
  o.winograd = false;
  Executor exec(context(), g, o);
  return exec.run({{"x", x}, {"r", r}}).at("y");
}

}  // namespace

TEST_CASE("conv2dAdd adds the residual's channel slice before the activation, bit for bit") {
  for (const ResidualCase& c : kResidualCases)
    for (bool shared : {false, true}) {
      CAPTURE(c.name);
      CAPTURE(shared);
      const Shape ws = weightShape(c.conv);
      const HostTensor x = exactTensor(c.conv.x, 1), w = exactTensor(ws, 2), b = exactTensor({1, c.conv.cout, 1, 1}, 3);
      const Shape ys = reference(c.conv, x, w, b).shape;
      const HostTensor r = exactTensor({ys.n, c.residualChannels, ys.h, ys.w}, 7);
      const HostTensor ref =
          cogstereo::ops::referenceConv2d(x, w, c.conv.bias ? &b : nullptr, c.conv.p, c.conv.act, &r, c.offset);
      CHECK(mismatches(runConvAdd(c, x, w, b, r, shared), ref) == 0);
      // The residual must matter: the plain conv differs.
      CHECK(mismatches(ref, reference(c.conv, x, w, b)) > 0);
    }
}

TEST_CASE("conv2dAdd rejects a residual of the wrong shape or offset with a clear message") {
  Graph g;
  auto x = g.input("x", {1, 8, 4, 4});
  auto w = g.constant("w", HostTensor({6, 8, 3, 3}));
  const Conv2dParams same{.padH = 1, .padW = 1};
  auto narrow = g.input("narrow", {1, 260, 4, 4});
  CHECK_THROWS_WITH(
      g.conv2dAdd(x, w, std::nullopt, narrow, 256, same, {}, "gru_z"),
      doctest::Contains("gru_z: residual 1x260x4x4, expected 1x(>= 262)x4x4 (output 1x6x4x4 at channel offset 256)"));
  auto small = g.input("small", {1, 6, 2, 4});
  CHECK_THROWS_WITH(g.conv2dAdd(x, w, std::nullopt, small, 0, same, {}, "gru_r"),
                    doctest::Contains("gru_r: residual 1x6x2x4, expected 1x(>= 6)x4x4"));
  auto wide = g.input("wide", {1, 384, 4, 4});
  CHECK_THROWS_WITH(g.conv2dAdd(x, w, std::nullopt, wide, 130, same, {}, "gru_q"),
                    doctest::Contains("gru_q: residual channel offset 130, expected a multiple of 4"));
  CHECK_NOTHROW(g.conv2dAdd(x, w, std::nullopt, wide, 128, same, {}, "gru_ok"));
}

TEST_CASE("on lavapipe Winograd's wide GEMMs run on the subgroup GEMM, linear layers and the rest on conv_gemm") {
  if (!isLavapipe()) return;
  auto kernels = [](int cout, int k, CompileOptions o) {
    Graph g;
    g.output("y", g.conv2d(g.input("x", {1, 16, 8, 8}), g.constant("w", HostTensor({cout, 16, k, k})), std::nullopt,
                           {.padH = k / 2, .padW = k / 2}, {}, "layer"));
    o.winograd = k == 3;
    return Executor(context(), g, o).shadersOf("layer");
  };
  const std::vector<std::string> winograd{"winograd_input", "gemm_subgroup", "winograd_output"};
  CHECK(kernels(128, 3, {}) == winograd);
  CHECK(kernels(124, 3, {})[1] == "conv_gemm");                         // too narrow for 8 lanes x 16 channels
  CHECK(kernels(128, 1, {}) == std::vector<std::string>{"conv_gemm"});  // a linear layer
  CompileOptions shared, off;
  shared.useSharedMemory = true;
  off.subgroupGemm = false;
  CHECK(kernels(128, 3, shared)[1] == "conv_gemm");
  CHECK(kernels(128, 3, off)[1] == "conv_gemm");
}
