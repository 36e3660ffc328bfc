#pragma once
// Constants laid out for the implicit-GEMM kernels (conv_gemm, conv_transpose_gemm and their
// 3-D twins), so every convolution family packs its weights and bias one way, and the bindings
// all convolution kernels share.
#include <cstdint>
#include <vector>

#include "cogstereo/tensor.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

// Weight texel ((tap * cin4 + c4) * 4 + lane) * cout4 + n4, lane = input channel % 4, zero for
// padding channels; tap runs over (kz,) ky, kx. `w` is a conv weight {Cout, Cin, KH, KW} (depth
// KD for 3-D) or, when transposed, {Cin, Cout, KH, KW}.
std::vector<float> packGemmWeights(const HostTensor& w, bool transposed, int64_t cin4, int64_t cout4);

// A bias padded to whole texels; zeros when there is none.
std::vector<float> packBias(const HostTensor* bias, int64_t cout);

// A convolution node's prepared constants, packed as above: weights (prepared 0) and bias
// (prepared 1). Refuses weights whose packed texels exceed 32-bit indices first.
NodeKernels gemmConvConstants(const Graph& graph, const Graph::Node& node, bool transposed, bool hasBias);

// The operands every convolution kernel binds first: the input, the weights and bias (prepared
// 0 and 1), then the output.
DispatchBuilder& bindConvOperands(const Graph::Node& node, DispatchBuilder& d);

// How many (output index, tap) pairs of one axis of a transposed convolution land inside the
// output (o = i * stride - pad + tap), for its exact FLOP count: padding trims border taps.
int64_t transposedTapsUsed(int64_t in, int64_t out, int64_t taps, int64_t stride, int64_t pad);

}  // namespace cogstereo::ops
