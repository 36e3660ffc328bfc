#pragma once
// Graph-building helpers for IGEV-Stereo: the layer patterns of upstream's modules (BasicConv,
// BasicConv_IN, Conv2x, ResidualBlock, MobileNetV2 blocks, ...) with the checkpoint's key
// names. Every weight comes through a WeightReader, once per key: the left and right branches
// share the constant.
#include <map>
#include <optional>
#include <string>

#include "cogstereo/graph.hpp"
#include "models/weight_reader.hpp"

namespace cogstereo::models {

class IgevBuilder {
 public:
  IgevBuilder(Graph& g, WeightReader& weights) : g_(g), w_(weights) {}

  Graph& graph() { return g_; }

  // A checkpoint tensor's values (its stored shape must be `shape`), for constants a model
  // derives from it; `constant` keeps such a derived value under its own key, once.
  std::vector<float> read(const std::string& key, const std::vector<int64_t>& shape) { return w_.floats(key, shape); }
  TensorRef constant(const std::string& key, HostTensor value) { return cached(key, std::move(value)); }

  // A per-channel vector as a {1, n, 1, 1} constant.
  TensorRef vec(const std::string& key, int64_t n);
  // A weight of PyTorch shape [O, I, (D,) H, W] as a constant.
  TensorRef weight(const std::string& key, const std::vector<int64_t>& shape);
  // conv2d, weight [cout, cin/groups, k, k] from `key`.weight, bias from `key`.bias if `bias`.
  TensorRef conv(TensorRef x, const std::string& node, const std::string& key, int64_t cout, int64_t cin, int64_t k,
                 Conv2dParams p, ActivationSpec act = {}, bool bias = true);
  // conv2d with the BatchNorm `bn` folded in (the conv's own bias, if any, folded too).
  TensorRef convBn(TensorRef x, const std::string& node, const std::string& conv, const std::string& bn, int64_t cout,
                   int64_t cinPerGroup, int64_t k, Conv2dParams p, ActivationSpec act, bool convBias = false);
  // BasicConv_IN: conv (no bias unless `bias`), affine-free InstanceNorm, LeakyReLU (or `act`).
  TensorRef convIn(TensorRef x, const std::string& node, const std::string& key, int64_t cout, int64_t cin, int64_t k,
                   Conv2dParams p, ActivationSpec act = kLeaky, bool bias = false);
  // Conv2x / Conv2x_IN with deconv and concat: ConvTranspose k4 s2 p1, (nearest resize to the
  // skip's size), concat with the skip, 3x3 conv to 2 * cout; instance or batch norm.
  TensorRef upConcat(TensorRef x, TensorRef skip, const std::string& node, const std::string& key, int64_t cin,
                     int64_t cout, bool batchNorm);
  // ResidualBlock: relu(down(x) + relu(bn2(conv2(relu(bn1(conv1(x))))))); with instanceNorm, the
  // same with affine-free InstanceNorms (RAFT-Stereo's feature net), which have no keys. Its nodes
  // are named after `node`, the key when empty (a block run on both images needs two names).
  TensorRef residualBlock(TensorRef x, const std::string& key, int64_t cin, int64_t cout, int stride,
                          bool instanceNorm = false, const std::string& node = "");
  // A context net's (net, inp) heads at one level, `key`.0 and `key`.1: a 3x3 conv to `hidden`
  // channels each, after a ResidualBlock (`key`.i.0, the conv `key`.i.1) when `residual`; net
  // gets tanh, inp relu, fused into the convs.
  std::pair<TensorRef, TensorRef> contextHeads(TensorRef x, const std::string& key, int64_t cin, int64_t hidden,
                                               bool residual);
  // BasicConv 3-D: Conv3d (no bias) + BatchNorm3d + LeakyReLU.
  TensorRef conv3dBn(TensorRef x, const std::string& key, int64_t cin, int64_t cout, int64_t k, int stride);
  // BasicConv 3-D deconv: ConvTranspose3d k4 s2 p1 (+ BatchNorm3d + LeakyReLU when batchNorm).
  TensorRef deconv3d(TensorRef x, const std::string& key, int64_t cin, int64_t cout, bool batchNorm);
  // FeatureAtt: volume * sigmoid(conv1x1(LeakyReLU(BN(conv1x1(feat))))) broadcast over depth.
  TensorRef featureAtt(TensorRef volume, TensorRef feat, const std::string& key, int64_t volumeChannels,
                       int64_t featChannels);
  // ConvGRU: h' = (1 - z) h + z q with z, r, q from k x k convs of [h, x...] plus the context
  // (channels [0, 3h) of `context` are cz, cr, cq; none for Selective-IGEV's plain GRUs). convz
  // and convr run as one conv.
  TensorRef convGru(TensorRef h, std::optional<TensorRef> context, const std::vector<TensorRef>& x,
                    const std::string& node, const std::string& key, int64_t hidden, int64_t inputChannels,
                    int64_t k = 3);
  // A conv's first `keep` output channels (of `cout`), weight and bias times `scale`, with `act`:
  // RAFT-Stereo's flow head x row negated, the 0.25 its and Selective-IGEV's masks carry. With a
  // power-of-two scale the products are the unscaled ones, scaled: no rounding is added.
  TensorRef convScaled(TensorRef x, const std::string& node, const std::string& key, int64_t cout, int64_t keep,
                       int64_t cin, int64_t k, float scale, ActivationSpec act = {});

  static constexpr ActivationSpec kLeaky{Activation::LeakyReLU, 0.01f};

 private:
  TensorRef cached(const std::string& key, HostTensor value);
  BatchNormValues batchNorm(const std::string& bn, int64_t c);

  Graph& g_;
  WeightReader& w_;
  std::map<std::string, TensorRef> constants_;
};

}  // namespace cogstereo::models
