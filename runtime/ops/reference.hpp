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
// Sum order per output: ky, kx, then the group's input channels; then + bias, then activation.
HostTensor referenceConv2d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias,
                           const Conv2dParams& params, const ActivationSpec& act);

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
// V[n, g, z, y, x] = (sum over the group's channels, in channel order starting
// from the first product, of L * R at x - z) / (C / groups),
// 0 for x < z.
HostTensor referenceGwcVolume(const HostTensor& left, const HostTensor& right, int groups, int disparities);
// Per pixel of {N, 1, D, H, W}: p = exp(l - max) / sum, then sum_z p_z * z in z order.
HostTensor referenceDisparityRegression(const HostTensor& logits);
// out[n, x2, y, x1] = sum over c in order from 0 of L[n, c, y, x1] * R[n, c, y, x2].
HostTensor referenceAllPairsCorrelation(const HostTensor& left, const HostTensor& right);
// Builds both pyramids level by level as PyTorch's avg_pool1d does, then samples them
// (Graph::geometryLookup gives the formulas).
HostTensor referenceGeometryLookup(const HostTensor& geo, const HostTensor& corr, const HostTensor& disp, int levels,
                                   int radius);

// Runs a whole graph on the CPU with the references above.
std::map<std::string, HostTensor> referenceRun(const Graph& graph, const std::map<std::string, HostTensor>& inputs);

}  // namespace cogstereo::ops
