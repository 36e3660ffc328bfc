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
                           const Conv2dParams& params, const ActivationSpec& act, const HostTensor* residual = nullptr,
                           int residualOffset = 0);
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
// Volumes; weight {Cout, Cin, KH, KW} with d = KD. Sum order per output: kz, ky, kx, then input
// channels; then + bias, then activation.
HostTensor referenceConv3d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias,
                           const Conv3dParams& params, const ActivationSpec& act);
// Weight {Cin, Cout, KH, KW} with d = KD. Sum order per output: kz, ky, kx (the taps that reach
// it), then input channels; then + bias, then activation.
HostTensor referenceConvTranspose3d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias,
                                    const Conv3dParams& params, const ActivationSpec& act);
// Bit-identical to PyTorch 1.13's CPU kernels (resize_ref.cpp says how).
HostTensor referenceResize(const HostTensor& x, int64_t outH, int64_t outW, ResizeMode mode);
// count_include_pad=True: the in-image taps summed rows then columns, divided by kernel^2.
HostTensor referenceAvgPool2d(const HostTensor& x, int kernel, int stride, int pad);
// ConvGRU gates, zr = cat[z, r]: r * h, and ((1 - z) * h) + (z * q).
HostTensor referenceGruReset(const HostTensor& zr, const HostTensor& h);
HostTensor referenceGruUpdate(const HostTensor& h, const HostTensor& zr, const HostTensor& q);
// Per pixel: e_k = exp(l_k - max), w_k = e_k / (sum of e, k = 0..8), then the sum over k = 0..8
// of (scale * disp at window tap k, 0 outside) * w_k. Both sums start at 0 and run in k order,
// which is PyTorch's when the output plane is a multiple of 32 pixels (the tail of a plane
// that is not, PyTorch 1.13 adds with 4 interleaved accumulators).
HostTensor referenceContextUpsample(const HostTensor& disp, const HostTensor& logits, float scale);
HostTensor referencePad(const HostTensor& x, int top, int bottom, int left, int right);  // replicate
HostTensor referenceCrop(const HostTensor& x, int top, int left, int64_t h, int64_t w);
// {N, 1, D, H, W} -> {N, D, H, W}: the same values, depth read as channels.
HostTensor referenceDepthToChannels(const HostTensor& volume);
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
// (Graph::geometryLookup gives the formulas); geo null: the correlation alone
// (Graph::correlationLookup).
HostTensor referenceGeometryLookup(const HostTensor* geo, const HostTensor& corr, const HostTensor& disp, int levels,
                                   int radius);

// LU-KSS (Graph::lukssAnchors / lukssFit / lukssApply give the definitions). The anchors'
// neighbours are found by brute force over all anchors, sorted by (squared distance, index).
// The quantile's order statistic: rank floor(theta * (n - 1)) of the n values.
int64_t lukssQuantileRank(int64_t pixels, double theta);
// tau as torch.quantile computes it in double from sorted U (NaN last, -0 as +0): lo + w (hi - lo)
// for w < 0.5, else hi - (hi - lo) (1 - w); lo itself when lo or hi is not finite.
double referenceLukssThreshold(const HostTensor& uncertainty, double theta);
HostTensor referenceLukssAnchors(const HostTensor& uncertainty, const LukssParams& p);
// The global non-anchor mean sums s and t over chunks of this many pixels, then the chunks.
constexpr int kLukssMeanChunk = 256;
HostTensor referenceLukssFit(const HostTensor& dNew, const HostTensor& dPrev, const HostTensor& anchorGraph,
                             const LukssParams& p);
HostTensor referenceLukssApply(const HostTensor& dNew, const HostTensor& fit);

// Runs a whole graph on the CPU with the references above.
std::map<std::string, HostTensor> referenceRun(const Graph& graph, const std::map<std::string, HostTensor>& inputs);

}  // namespace cogstereo::ops
