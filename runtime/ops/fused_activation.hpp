#pragma once
// How the GEMM kernels (conv_gemm, conv_transpose_gemm, winograd_output) fuse an activation
// (shaders/include/activation.glsl): the piecewise-linear ones (none, ReLU, ReLU6, leaky ReLU)
// through the push member act with ACT specialized to none, so that one pipeline serves all
// four; sigmoid, tanh and GELU through ACT, each its own pipeline. Fewer pipelines is less to
// create and, on lavapipe, less LLVM at first dispatch; a run-time choice among the transcendental
// ones as well would put all of their code in every pipeline, which costs LLVM more than it saves.
#include "cogstereo/graph.hpp"
#include "ops/dispatch_builder.hpp"

namespace cogstereo::ops {

inline DispatchBuilder& specifyActivation(DispatchBuilder& d, const ActivationSpec& a) {
  const int code = static_cast<int>(a.kind);
  const bool linear = a.kind <= Activation::LeakyReLU;
  return d.spec({{"ACT", linear ? static_cast<int>(Activation::None) : code}})
      .push({{"act", code}, {"alpha", a.alpha}});
}

}  // namespace cogstereo::ops
