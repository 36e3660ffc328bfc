#pragma once
// A small graph with one node of every kernel family and a shape of every kind (padding
// lanes, strides, broadcast), shared by the graph tests and the digest tool.
#include <random>

#include "cogstereo/graph.hpp"

namespace testutil {

inline cogstereo::HostTensor sampleTensor(cogstereo::Shape s, uint32_t seed, float scale) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-scale, scale);
  cogstereo::HostTensor t(s);
  for (float& v : t.data) v = u(rng);
  return t;
}

inline cogstereo::Shape sampleInputShape() { return {1, 3, 30, 42}; }

inline cogstereo::Graph buildSampleGraph() {
  using namespace cogstereo;
  Graph g;
  auto x = g.input("image", sampleInputShape());
  auto stem = g.conv2d(x, g.constant("stem.w", sampleTensor({18, 3, 3, 3}, 1, 0.4f)),
                       g.constant("stem.b", sampleTensor({1, 18, 1, 1}, 2, 0.1f)),
                       {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}, {Activation::ReLU6}, "stem");
  auto dw = g.conv2d(stem, g.constant("dw.w", sampleTensor({18, 1, 3, 3}, 3, 0.4f)), std::nullopt,
                     {.padH = 1, .padW = 1, .groups = 18}, {Activation::ReLU6}, "dw");
  auto pw = g.conv2d(dw, g.constant("pw.w", sampleTensor({18, 18, 1, 1}, 4, 0.3f)), std::nullopt, {}, {}, "pw");
  auto res = g.add(pw, stem, "residual");
  auto gate = g.activation(
      g.conv2d(res, g.constant("gate.w", sampleTensor({1, 18, 1, 1}, 5, 0.3f)), std::nullopt, {}, {}, "gate_conv"),
      {Activation::Sigmoid}, "gate");
  auto gated = g.mul(res, gate, "gated");  // one channel broadcast over 18
  auto scale = g.mul(gated, g.constant("layer_scale", sampleTensor({1, 18, 1, 1}, 6, 1.0f)), "layer_scale");
  // A ViT-style detour: the 15x21 grid as tokens behind a class token, normalised, and back.
  auto tokens = g.prependToken(scale, g.constant("cls", sampleTensor({1, 18, 1, 1}, 9, 1.0f)), "tokens");
  auto norm = g.layerNorm(tokens, g.constant("norm.gamma", sampleTensor({1, 18, 1, 1}, 10, 1.0f)),
                          g.constant("norm.beta", sampleTensor({1, 18, 1, 1}, 11, 0.1f)), 1e-6f, "norm");
  auto grid = g.tokensToImage(norm, 1, 15, 21, "grid");
  auto mlp = g.conv2d(grid, g.constant("mlp.w", sampleTensor({40, 18, 1, 1}, 7, 0.3f)),
                      g.constant("mlp.b", sampleTensor({1, 40, 1, 1}, 8, 0.1f)), {}, {Activation::GELU}, "mlp");
  auto act = g.activation(mlp, {Activation::Tanh}, "tanh");
  // A DPT-style head: transposed-conv upsampling, then a bilinear resize to an odd size.
  auto up = g.convTranspose2d(act, g.constant("up.w", sampleTensor({40, 6, 2, 2}, 12, 0.3f)),
                              g.constant("up.b", sampleTensor({1, 6, 1, 1}, 13, 0.1f)), {.strideH = 2, .strideW = 2},
                              {Activation::ReLU}, "up");
  auto out = g.resize(up, 37, 47, ResizeMode::BilinearAlignCorners, "resize");
  g.output("features", out);
  g.output("gate", gate);
  return g;
}

}  // namespace testutil
