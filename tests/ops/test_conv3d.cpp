// Conv3d and ConvTranspose3d: their kernel cases (ops/conv3d_cases.cpp,
// ops/conv_transpose3d_cases.cpp), the references on a hand-computed case, a depth-1 input as
// a volume, the FLOPs they report, and the builders' and planner's checks.
#include <doctest/doctest.h>

#include "ops/ops.hpp"
#include "ops/reference.hpp"
#include "test_util.hpp"

using namespace testutil;

namespace {

Shape volume(int64_t n, int64_t c, int64_t d, int64_t h, int64_t w) {
  Shape s{n, c, h, w};
  s.d = d;
  return s;
}

const ActivationSpec kLeaky{Activation::LeakyReLU, 0.01f};

}  // namespace

TEST_CASE("conv3d matches the reference on its kernel cases") { checkKernelCases(OpKind::Conv3d); }

TEST_CASE("conv_transpose3d matches the reference on its kernel cases") { checkKernelCases(OpKind::ConvTranspose3d); }

TEST_CASE("conv3d reference follows PyTorch's definition on a hand-computed case") {
  // 1 channel, 3x3x3 ones, k2 s1 p0 with weight (kz, ky, kx) = 1 + kz * 4 + ky * 2 + kx:
  // every output is the sum of the weights, 36; the transposed k2 s1 p0 on one voxel of value 2
  // gives 2 * w at output (kz, ky, kx).
  HostTensor w(volume(1, 1, 2, 2, 2));
  for (int t = 0; t < 8; ++t) w.data[static_cast<size_t>(t)] = 1.0f + static_cast<float>(t);
  const HostTensor y = cogstereo::ops::referenceConv3d(HostTensor(volume(1, 1, 3, 3, 3), 1.0f), w, nullptr, {1, 0}, {});
  CHECK(y.shape == volume(1, 1, 2, 2, 2));
  for (float v : y.data) CHECK(v == 36.0f);
  const HostTensor t =
      cogstereo::ops::referenceConvTranspose3d(HostTensor(volume(1, 1, 1, 1, 1), 2.0f), w, nullptr, {1, 0}, {});
  CHECK(t.shape == volume(1, 1, 2, 2, 2));
  CHECK(t.at(0, 0, 1, 0, 1) == 2.0f * w.at(0, 0, 1, 0, 1));
  CHECK(t.at(0, 0, 0, 1, 0) == 2.0f * w.at(0, 0, 0, 1, 0));
}

TEST_CASE("conv3d takes a depth-1 input as a volume of depth 1: k3 p1 uses the middle weight slice") {
  // Shape cannot tell an image from a depth-1 volume, so both ops accept it; the padded slices
  // contribute nothing, which makes the result the 2-D conv with the weight's middle slice.
  const Shape xs{1, 8, 5, 6};
  const HostTensor x = exactTensor(xs, 7), w = exactTensor(volume(4, 8, 3, 3, 3), 8), b = exactTensor({1, 4, 1, 1}, 9);
  HostTensor middle({4, 8, 3, 3});
  for (int64_t co = 0; co < 4; ++co)
    for (int64_t ci = 0; ci < 8; ++ci)
      for (int64_t ky = 0; ky < 3; ++ky)
        for (int64_t kx = 0; kx < 3; ++kx) middle.at(co, ci, ky, kx) = w.at(co, ci, 1, ky, kx);
  Graph g;
  auto tx = g.input("x", xs);
  auto y3 = g.conv3d(tx, g.constant("w", w), g.constant("b", b), {1, 1}, kLeaky, "c3");
  auto y2 = g.conv2d(tx, g.constant("w2", middle), g.constant("b2", b), {.padH = 1, .padW = 1}, kLeaky, "c2");
  g.output("y3", y3);
  g.output("y2", y2);
  CHECK(g.shape(y3) == Shape{1, 4, 5, 6});
  Executor exec(context(), g, poisoned());
  auto out = exec.run({{"x", x}});
  CHECK(mismatches(out.at("y3"), out.at("y2")) == 0);
  // The transposed k4 s2 p1 doubles a depth of 1 into 2.
  Graph gt;
  auto yt =
      gt.convTranspose3d(gt.input("x", xs), gt.constant("w", HostTensor(volume(8, 4, 4, 4, 4))), std::nullopt, {2, 1});
  CHECK(gt.shape(yt) == volume(1, 4, 2, 10, 12));
}

TEST_CASE("conv3d and conv_transpose3d report 2 x the multiply-adds they do") {
  const DeviceInfo& dev = context().device();
  Graph g;
  auto x = g.input("x", volume(1, 8, 4, 5, 6));
  g.conv3d(x, g.constant("w", HostTensor(volume(16, 8, 3, 3, 3))), std::nullopt, {2, 1});
  g.convTranspose3d(x, g.constant("wt", HostTensor(volume(8, 4, 4, 4, 4))), std::nullopt, {2, 1});
  // conv: every tap of every output, padding included: output 2x3x3.
  CHECK(cogstereo::ops::planNode(g, 0, {&dev, false}).flops == 2.0 * (16 * 2 * 3 * 3) * 8 * 27);
  // k4 s2 p1: per axis, taps landing inside the output = 4 * in - 2 (one lost at each border).
  CHECK(cogstereo::ops::planNode(g, 1, {&dev, false}).flops == 2.0 * 8 * 4 * (4 * 4 - 2) * (4 * 5 - 2) * (4 * 6 - 2));
}

TEST_CASE("conv3d shape inference rejects inconsistent layers with a clear message") {
  Graph g;
  auto x = g.input("x", volume(1, 8, 4, 5, 6));
  CHECK_THROWS_WITH(g.conv3d(x, g.constant("w_a", HostTensor(volume(16, 4, 3, 3, 3))), std::nullopt, {1, 1}, {}, "c_a"),
                    "c_a: weight 16x4x3x3x3 expects 4 input channels, input 1x8x4x5x6 has 8");
  auto w = g.constant("w", HostTensor(volume(16, 8, 3, 3, 3)));
  CHECK_THROWS_WITH(g.conv3d(x, w, g.constant("b_b", HostTensor({1, 8, 1, 1})), {1, 1}, {}, "c_b"),
                    "c_b: bias 1x8x1x1, expected 1x16x1x1");
  CHECK_THROWS_WITH(g.conv3d(x, w, std::nullopt, {0, 1}, {}, "c_c"), "c_c: stride 0, expected >= 1");
  CHECK_THROWS_WITH(g.conv3d(x, w, std::nullopt, {1, -1}, {}, "c_d"), "c_d: padding -1, expected >= 0");
  CHECK_THROWS_WITH(g.conv3d(x, g.constant("w_e", HostTensor(volume(4, 8, 5, 3, 3))), std::nullopt, {}, {}, "c_e"),
                    "c_e: input 1x8x4x5x6 is smaller than the 5x3x3 kernel (padding 0)");
  CHECK_THROWS_WITH(g.conv3d(x, g.input("w_in", volume(16, 8, 3, 3, 3)), std::nullopt, {}, {}, "c_f"),
                    doctest::Contains("c_f: the weight must be a constant"));
  CHECK_THROWS_WITH(g.conv3d(x, w, g.input("b_in", {1, 16, 1, 1}), {}, {}, "c_g"), "c_g: the bias must be a constant");
  // A volume reaching an op written for images is refused there.
  auto y = g.conv3d(x, w, std::nullopt, {1, 1}, {}, "c_ok");
  CHECK_THROWS_WITH(g.instanceNorm(y, 1e-5f, {}, "in_a"),
                    "in_a: input 0 is the volume 1x16x4x5x6; instance_norm takes images (depth 1)");
}

TEST_CASE("conv_transpose3d shape inference rejects inconsistent layers with a clear message") {
  Graph g;
  auto x = g.input("x", volume(1, 8, 2, 3, 4));
  CHECK_THROWS_WITH(
      g.convTranspose3d(x, g.constant("w_a", HostTensor(volume(4, 8, 4, 4, 4))), std::nullopt, {2, 1}, {}, "t_a"),
      "t_a: weight 4x8x4x4x4 expects 4 input channels, input 1x8x2x3x4 has 8");
  auto w = g.constant("w", HostTensor(volume(8, 4, 4, 4, 4)));
  CHECK_THROWS_WITH(g.convTranspose3d(x, w, g.constant("b_b", HostTensor({1, 8, 1, 1})), {2, 1}, {}, "t_b"),
                    "t_b: bias 1x8x1x1, expected 1x4x1x1");
  CHECK_THROWS_WITH(g.convTranspose3d(x, w, std::nullopt, {0, 1}, {}, "t_c"), "t_c: stride 0, expected >= 1");
  CHECK_THROWS_WITH(g.convTranspose3d(x, w, std::nullopt, {2, -1}, {}, "t_d"), "t_d: padding -1, expected >= 0");
  auto w1 = g.constant("w1", HostTensor(volume(8, 4, 2, 2, 2)));
  CHECK_THROWS_WITH(g.convTranspose3d(g.input("x1", volume(1, 8, 1, 1, 1)), w1, std::nullopt, {1, 1}, {}, "t_e"),
                    "t_e: the output would be 0x0x0 (D x H x W)");
  CHECK_THROWS_WITH(g.convTranspose3d(x, g.input("w_in", volume(8, 4, 4, 4, 4)), std::nullopt, {}, {}, "t_f"),
                    doctest::Contains("t_f: the weight must be a constant"));
}

TEST_CASE("conv3d rejects volumes beyond 32-bit texel indices when planned") {
  // 2 x 1024 x 2048 x 2048 texels: nothing is allocated, the plan refuses it. The transposed
  // case's input fits (2^30 texels) and its doubled output does not.
  const DeviceInfo& dev = context().device();
  Graph g;
  auto x = g.input("x", volume(1, 8, 1024, 2048, 2048));
  g.conv3d(x, g.constant("w", HostTensor(volume(8, 8, 1, 1, 1))), std::nullopt, {}, {}, "big");
  CHECK_THROWS_WITH(cogstereo::ops::planNode(g, 0, {&dev, false}),
                    "big: the input 'x' has 8589934592 texels; kernels index with 32 bits (at most 2^31 - 1)");
  Graph gt;
  auto xt = gt.input("x", volume(1, 8, 512, 1024, 1024));
  gt.convTranspose3d(xt, gt.constant("w", HostTensor(volume(8, 8, 2, 2, 2))), std::nullopt, {2, 0}, {}, "big_t");
  CHECK_THROWS_WITH(cogstereo::ops::planNode(gt, 0, {&dev, false}),
                    "big_t: the output has 8589934592 texels; kernels index with 32 bits (at most 2^31 - 1)");
}
