#include "models/igev_builder.hpp"

namespace cogstereo::models {

namespace {
constexpr float kBatchNormEps = 1e-5f;
constexpr float kInstanceNormEps = 1e-5f;
}  // namespace

TensorRef IgevBuilder::cached(const std::string& key, HostTensor value) {
  auto it = constants_.find(key);
  if (it != constants_.end()) return it->second;
  return constants_[key] = g_.constant(key, std::move(value));
}

TensorRef IgevBuilder::weight(const std::string& key, const std::vector<int64_t>& shape) {
  if (auto it = constants_.find(key); it != constants_.end()) return it->second;
  return cached(key, HostTensor(weightTensorShape(shape), read(key, shape)));
}

TensorRef IgevBuilder::vec(const std::string& key, int64_t n) {
  if (auto it = constants_.find(key); it != constants_.end()) return it->second;
  return cached(key, HostTensor(Shape{1, n, 1, 1}, read(key, {n})));
}

BatchNormValues IgevBuilder::batchNorm(const std::string& bn, int64_t c) {
  return {read(bn + ".weight", {c}), read(bn + ".bias", {c}), read(bn + ".running_mean", {c}),
          read(bn + ".running_var", {c})};
}

TensorRef IgevBuilder::conv(TensorRef x, const std::string& node, const std::string& key, int64_t cout, int64_t cin,
                            int64_t k, Conv2dParams p, ActivationSpec act, bool bias) {
  auto wt = weight(key + ".weight", {cout, cin / p.groups, k, k});
  std::optional<TensorRef> b;
  if (bias) b = vec(key + ".bias", cout);
  return g_.conv2d(x, wt, b, p, act, node);
}

TensorRef IgevBuilder::convBn(TensorRef x, const std::string& node, const std::string& conv, const std::string& bn,
                              int64_t cout, int64_t cinPerGroup, int64_t k, Conv2dParams p, ActivationSpec act,
                              bool convBias) {
  const std::string key = conv + "+" + bn;  // the folded pair, shared by the left and right branches
  auto wIt = constants_.find(key + ".weight");
  if (wIt == constants_.end()) {
    const std::vector<int64_t> shape{cout, cinPerGroup, k, k};
    FoldedConv f = foldBatchNormValues(read(conv + ".weight", shape), shape,
                                       convBias ? read(conv + ".bias", {cout}) : std::vector<float>{},
                                       batchNorm(bn, cout), kBatchNormEps, 0);
    cached(key + ".weight", std::move(f.weight));
    cached(key + ".bias", std::move(f.bias));
  }
  return g_.conv2d(x, constants_.at(key + ".weight"), constants_.at(key + ".bias"), p, act, node);
}

TensorRef IgevBuilder::convIn(TensorRef x, const std::string& node, const std::string& key, int64_t cout, int64_t cin,
                              int64_t k, Conv2dParams p, ActivationSpec act, bool bias) {
  auto y = conv(x, node + ".conv", key, cout, cin, k, p, {}, bias);
  return g_.instanceNorm(y, kInstanceNormEps, act, node + ".IN");
}

TensorRef IgevBuilder::upConcat(TensorRef x, TensorRef skip, const std::string& node, const std::string& key,
                                int64_t cin, int64_t cout, bool batchNorm) {
  const ConvTranspose2dParams up{.strideH = 2, .strideW = 2, .padH = 1, .padW = 1};
  const std::string c1 = key + ".conv1";
  TensorRef y;
  if (batchNorm) {
    const std::string fk = c1 + ".conv+bn";
    if (!constants_.count(fk + ".weight")) {
      const std::vector<int64_t> shape{cin, cout, 4, 4};
      FoldedConv f = foldBatchNormValues(read(c1 + ".conv.weight", shape), shape, {}, this->batchNorm(c1 + ".bn", cout),
                                         kBatchNormEps, 1);
      cached(fk + ".weight", std::move(f.weight));
      cached(fk + ".bias", std::move(f.bias));
    }
    y = g_.convTranspose2d(x, constants_.at(fk + ".weight"), constants_.at(fk + ".bias"), up, kLeaky, node + ".conv1");
  } else {
    y = g_.convTranspose2d(x, weight(c1 + ".conv.weight", {cin, cout, 4, 4}), std::nullopt, up, {}, node + ".conv1");
    y = g_.instanceNorm(y, kInstanceNormEps, kLeaky, node + ".conv1.IN");
  }
  const Shape s = g_.shape(skip);
  if (g_.shape(y).h != s.h || g_.shape(y).w != s.w) y = g_.resize(y, s.h, s.w, ResizeMode::Nearest, node + ".resize");
  y = g_.concat({y, skip}, node + ".cat");
  const std::string c2 = key + ".conv2";
  const Conv2dParams same{.padH = 1, .padW = 1};
  if (batchNorm) return convBn(y, node + ".conv2", c2 + ".conv", c2 + ".bn", 2 * cout, 2 * cout, 3, same, kLeaky);
  return convIn(y, node + ".conv2", c2 + ".conv", 2 * cout, 2 * cout, 3, same);
}

TensorRef IgevBuilder::residualBlock(TensorRef x, const std::string& key, int64_t cin, int64_t cout, int stride,
                                     bool instanceNorm, const std::string& node) {
  const std::string& n = node.empty() ? key : node;
  const Conv2dParams first{.strideH = stride, .strideW = stride, .padH = 1, .padW = 1};
  const Conv2dParams same{.padH = 1, .padW = 1}, down{.strideH = stride, .strideW = stride};
  const ActivationSpec relu{Activation::ReLU};
  const bool project = stride != 1 || cin != cout;
  TensorRef y;
  if (instanceNorm) {
    y = convIn(x, n + ".conv1", key + ".conv1", cout, cin, 3, first, relu, true);
    y = convIn(y, n + ".conv2", key + ".conv2", cout, cout, 3, same, relu, true);
    if (project) x = convIn(x, n + ".downsample", key + ".downsample.0", cout, cin, 1, down, {}, true);
  } else {
    y = convBn(x, n + ".conv1", key + ".conv1", key + ".norm1", cout, cin, 3, first, relu, true);
    y = convBn(y, n + ".conv2", key + ".conv2", key + ".norm2", cout, cout, 3, same, relu, true);
    if (project)
      x = convBn(x, n + ".downsample", key + ".downsample.0", key + ".downsample.1", cout, cin, 1, down, {}, true);
  }
  return g_.activation(g_.add(x, y, n + ".add"), relu, n + ".relu");
}

std::pair<TensorRef, TensorRef> IgevBuilder::contextHeads(TensorRef x, const std::string& key, int64_t cin,
                                                          int64_t hidden, bool residual) {
  const ActivationSpec act[2] = {{Activation::Tanh}, {Activation::ReLU}};  // net = tanh(.), inp = relu(.)
  TensorRef out[2];
  for (int i = 0; i < 2; ++i) {
    const std::string hk = key + "." + std::to_string(i);
    TensorRef y = x;
    if (residual) y = residualBlock(x, hk + ".0", cin, cin, 1);
    out[i] = conv(y, hk, residual ? hk + ".1" : hk, hidden, cin, 3, {.padH = 1, .padW = 1}, act[i]);
  }
  return {out[0], out[1]};
}

TensorRef IgevBuilder::conv3dBn(TensorRef x, const std::string& key, int64_t cin, int64_t cout, int64_t k, int stride) {
  const std::string fk = key + ".conv+bn";
  if (!constants_.count(fk + ".weight")) {
    const std::vector<int64_t> shape{cout, cin, k, k, k};
    FoldedConv f = foldBatchNormValues(read(key + ".conv.weight", shape), shape, {}, batchNorm(key + ".bn", cout),
                                       kBatchNormEps, 0);
    cached(fk + ".weight", std::move(f.weight));
    cached(fk + ".bias", std::move(f.bias));
  }
  return g_.conv3d(x, constants_.at(fk + ".weight"), constants_.at(fk + ".bias"),
                   {.stride = stride, .pad = static_cast<int>(k / 2)}, kLeaky, key);
}

TensorRef IgevBuilder::deconv3d(TensorRef x, const std::string& key, int64_t cin, int64_t cout, bool batchNorm) {
  const Conv3dParams up{.stride = 2, .pad = 1};
  const std::vector<int64_t> shape{cin, cout, 4, 4, 4};
  if (!batchNorm) return g_.convTranspose3d(x, weight(key + ".conv.weight", shape), std::nullopt, up, {}, key);
  FoldedConv f = foldBatchNormValues(read(key + ".conv.weight", shape), shape, {}, this->batchNorm(key + ".bn", cout),
                                     kBatchNormEps, 1);
  auto wt = cached(key + ".conv+bn.weight", std::move(f.weight));
  auto b = cached(key + ".conv+bn.bias", std::move(f.bias));
  return g_.convTranspose3d(x, wt, b, up, kLeaky, key);
}

TensorRef IgevBuilder::featureAtt(TensorRef volume, TensorRef feat, const std::string& key, int64_t volumeChannels,
                                  int64_t featChannels) {
  const int64_t mid = featChannels / 2;
  auto a = convBn(feat, key + ".feat_att.0", key + ".feat_att.0.conv", key + ".feat_att.0.bn", mid, featChannels, 1, {},
                  kLeaky);
  auto gate = conv(a, key + ".feat_att.1", key + ".feat_att.1", volumeChannels, mid, 1, {}, {Activation::Sigmoid});
  return g_.mul(volume, gate, key);
}

TensorRef IgevBuilder::convGru(TensorRef h, std::optional<TensorRef> context, const std::vector<TensorRef>& x,
                               const std::string& node, const std::string& key, int64_t hidden, int64_t inputChannels,
                               int64_t k) {
  const int64_t cin = hidden + inputChannels;
  const std::string zrKey = key + ".convz+convr";
  if (!constants_.count(zrKey + ".weight")) {
    // convz's output channels, then convr's: z lands in [0, hidden), r in [hidden, 2 hidden).
    std::vector<float> w = read(key + ".convz.weight", {hidden, cin, k, k});
    const std::vector<float> wr = read(key + ".convr.weight", {hidden, cin, k, k});
    w.insert(w.end(), wr.begin(), wr.end());
    std::vector<float> b = read(key + ".convz.bias", {hidden});
    const std::vector<float> br = read(key + ".convr.bias", {hidden});
    b.insert(b.end(), br.begin(), br.end());
    cached(zrKey + ".weight", HostTensor(Shape{2 * hidden, cin, k, k}, std::move(w)));
    cached(zrKey + ".bias", HostTensor(Shape{1, 2 * hidden, 1, 1}, std::move(b)));
  }
  std::vector<TensorRef> hx = {h};
  hx.insert(hx.end(), x.begin(), x.end());
  const int pad = static_cast<int>(k / 2);
  const Conv2dParams same{.padH = pad, .padW = pad};
  // With a context its terms are added inside the conv (cz, cr at 0, cq at 2 hidden).
  auto conv = [&](TensorRef in, TensorRef w, TensorRef b, int contextOffset, Activation act, const std::string& n) {
    if (context) return g_.conv2dAdd(in, w, b, *context, contextOffset, same, {act}, n);
    return g_.conv2d(in, w, b, same, {act}, n);
  };
  auto zr = conv(g_.concat(hx, node + ".hx"), constants_.at(zrKey + ".weight"), constants_.at(zrKey + ".bias"), 0,
                 Activation::Sigmoid, node + ".zr");
  std::vector<TensorRef> rhx = {g_.gruReset(zr, h, node + ".rh")};
  rhx.insert(rhx.end(), x.begin(), x.end());
  auto q = conv(g_.concat(rhx, node + ".rhx"), weight(key + ".convq.weight", {hidden, cin, k, k}),
                vec(key + ".convq.bias", hidden), static_cast<int>(2 * hidden), Activation::Tanh, node + ".q");
  return g_.gruUpdate(h, zr, q, node);
}

TensorRef IgevBuilder::convScaled(TensorRef x, const std::string& node, const std::string& key, int64_t cout,
                                  int64_t keep, int64_t cin, int64_t k, float scale, ActivationSpec act) {
  const std::string derived = key + "*" + std::to_string(scale);
  if (!constants_.count(derived + ".weight")) {
    std::vector<float> w = read(key + ".weight", {cout, cin, k, k}), b = read(key + ".bias", {cout});
    w.resize(static_cast<size_t>(keep * cin * k * k));
    b.resize(static_cast<size_t>(keep));
    for (float& v : w) v *= scale;
    for (float& v : b) v *= scale;
    cached(derived + ".weight", HostTensor(Shape{keep, cin, k, k}, std::move(w)));
    cached(derived + ".bias", HostTensor(Shape{1, keep, 1, 1}, std::move(b)));
  }
  const int pad = static_cast<int>(k / 2);
  return g_.conv2d(x, constants_.at(derived + ".weight"), constants_.at(derived + ".bias"), {.padH = pad, .padW = pad},
                   act, node);
}

}  // namespace cogstereo::models
