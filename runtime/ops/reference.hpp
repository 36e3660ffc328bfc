#pragma once
// Plain C++ references of every op: the ground truth shader tests compare against. Written
// for clarity, summing in the documented order with separate multiply and add (the library is
// built with -ffp-contract=off), which is what makes exact comparisons possible.
#include <map>
#include <string>
#include <vector>

#include "cogstereo/graph.hpp"
#include "cogstereo/tensor.hpp"

namespace cogstereo::ops {

float referenceActivate(float x, const ActivationSpec& act);
HostTensor referenceActivation(const HostTensor& x, const ActivationSpec& act);
HostTensor referenceBinary(BinaryOp op, const HostTensor& a, const HostTensor& b);
// Sum order per output: ky, kx, then the group's input channels; then + bias, then
// + residual channel residualOffset + co (conv2dAdd; residual may be null), then activation.
HostTensor referenceConv2d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias,
                           const Conv2dParams& params, const ActivationSpec& act,
                           const HostTensor* residual = nullptr, int residualOffset = 0);
// The same sum accumulated in double and rounded once before the activation: the ground truth
// for kernels that sum differently (Winograd).
HostTensor referenceConv2dInDouble(const HostTensor& x, const HostTensor& weight, const HostTensor* bias,
                                   const Conv2dParams& params, const ActivationSpec& act,
                                   const HostTensor* residual = nullptr, int residualOffset = 0);

// Per (n, h, w): (x - mean) / sqrt(biased variance + eps) * gamma + beta, statistics in double.
HostTensor referenceLayerNorm(const HostTensor& x, const HostTensor& gamma, const HostTensor& beta, float eps);
// Per (n, c): act((x - mean) / sqrt(biased variance + eps)), statistics in double.
HostTensor referenceInstanceNorm(const HostTensor& x, float eps, const ActivationSpec& act);
HostTensor referenceConcat(const std::vector<const HostTensor*>& inputs);  // along channels
// Per head: softmax over keys of (q . k) * scale, in double, then the weighted sum of v.
HostTensor referenceAttention(const HostTensor& q, const HostTensor& k, const HostTensor& v, const AttentionParams& p);
// Weight {Cin, Cout, KH, KW}. Sum order per output: ky, kx (the taps that reach it), then input
// channels; then + bias, then activation.
HostTensor referenceConvTranspose2d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias,
                                    const ConvTranspose2dParams& params, const ActivationSpec& act);
// Bit-identical to PyTorch 1.13's CPU kernels (resize_ref.cpp says how).
HostTensor referenceResize(const HostTensor& x, int64_t outH, int64_t outW, ResizeMode mode);
HostTensor referencePrependToken(const HostTensor& image, const HostTensor& token);
HostTensor referenceTokensToImage(const HostTensor& tokens, int skip, int64_t h, int64_t w);

// Runs a whole graph on the CPU with the references above.
std::map<std::string, HostTensor> referenceRun(const Graph& graph, const std::map<std::string, HostTensor>& inputs);

}  // namespace cogstereo::ops
