// CogStereo as a Graph: DAv2 on the left image, then IGEV with CogStereo's modules at its hook
// points, as weights/reference/cogstereo.py wires them (docs/models.md §7.1):
//   logits --Uncertainty Adapter--> U (1/4, once)
//   F_sc = UG-SCA(U, DAv2 features), added once to the 1/4-level GRU context
//   anchors from U once; every iteration the new disparity is aligned by LU-KSS
#include "cogstereo/cogstereo_net.hpp"
#include "models/dav2_graph.hpp"
#include "models/igev_builder.hpp"
#include "models/igev_graph.hpp"

namespace cogstereo {

namespace {

constexpr Conv2dParams kSame3{.padH = 1, .padW = 1};
constexpr ActivationSpec kReLU{Activation::ReLU};

class CogStereoHooks : public models::IgevHooks {
 public:
  CogStereoHooks(Graph& g, models::WeightReader& weights, const CogStereoConfig& cfg, TensorRef features, bool stages)
      : g_(g), w_(weights), b_(g, weights), cfg_(cfg), features_(features), stages_(stages) {}

  // The Uncertainty Adapter on the logits as D channels: log variance at 1/4.
  void onCost(TensorRef logits) override {
    const CogModulesConfig& m = cfg_.modules;
    auto x = g_.depthToChannels(logits, "adapter.logits");
    x = b_.conv(x, "adapter.conv1", "adapter.conv1", m.adapterChannels, cfg_.igev.disparities(), 3, kSame3, kReLU);
    uncertainty_ = b_.conv(x, "adapter.conv2", "adapter.conv2", 1, m.adapterChannels, 3, kSame3);
    stage("uncertainty_04", uncertainty_);
    // LU-KSS's anchors and their neighbours, once: they depend on U alone.
    anchorGraph_ = g_.lukssAnchors(uncertainty_, lukssParams(), "lukss.anchors");
    stage("anchor_graph", anchorGraph_);
  }

  // UG-SCA: softmax(phi_q(Conv(U)) phi_k(F)^T / sqrt(d)) phi_v(F), injected through a 3x3 conv
  // into (cz, cr, cq), once: U and F do not change over the iterations.
  TensorRef onContext04(TensorRef context) override {
    const CogModulesConfig& m = cfg_.modules;
    const Shape quarter = g_.shape(context);
    const int64_t d = m.attentionDim, pixels = quarter.h * quarter.w;
    auto q = b_.conv(uncertainty_, "ugsca.query_conv", "ugsca.query_conv", d, 1, 3, kSame3, kReLU);
    q = b_.conv(q, "ugsca.query_proj", "ugsca.query_proj", d, d, 1, {});
    q = g_.reshape(q, {1, d, 1, pixels}, "ugsca.queries");

    TensorRef f = features_;
    if (m.feature == CogModulesConfig::Feature::Dpt)  // DEFOM-style: the fused map at 1/4
      f = g_.resize(f, quarter.h, quarter.w, ResizeMode::BilinearAlignCorners, "ugsca.features_04");
    const Shape fs = g_.shape(f);
    auto tokens = g_.reshape(f, {1, fs.c, 1, fs.h * fs.w}, "ugsca.tokens");
    auto kv = g_.linear(tokens, keyValueWeight(fs.c), keyValueBias(), {}, "ugsca.key_value");
    AttentionParams ap;
    ap.heads = static_cast<int>(m.attentionHeads);
    ap.dim = static_cast<int>(d);
    ap.vOffset = static_cast<int>(d);
    auto fsc = g_.reshape(g_.attention(q, kv, kv, ap, "ugsca.attention"), {1, d, quarter.h, quarter.w}, "ugsca.f_sc");
    stage("f_sc", fsc);

    const int64_t h3 = 3 * cfg_.igev.hiddenDim;
    if (!m.gateByUncertainty) {
      return g_.conv2dAdd(fsc, b_.weight("ugsca.inject.weight", {h3, d, 3, 3}), b_.vec("ugsca.inject.bias", h3),
                          context, 0, kSame3, {}, "ugsca.inject");
    }
    auto delta = b_.conv(fsc, "ugsca.inject", "ugsca.inject", h3, d, 3, kSame3);
    auto gate = g_.activation(uncertainty_, {Activation::Sigmoid}, "ugsca.gate");
    return g_.add(context, g_.mul(delta, gate, "ugsca.gated"), "ugsca.injected");
  }

  // LU-KSS: the new disparity aligned to the previous one by each anchor's fitted (s, t), the
  // other pixels by the mean of the anchors' (all, or their K nearest).
  TensorRef onIteration(int k, TensorRef dispNew, TensorRef dispPrev) override {
    const std::string n = "iter" + std::to_string(k) + ".lukss";
    auto fit = g_.lukssFit(dispNew, dispPrev, anchorGraph_, lukssParams(), n + "_fit");
    stage("lukss_fit_" + std::to_string(k), fit);
    return g_.lukssApply(dispNew, fit, n);
  }

  TensorRef uncertainty() const { return uncertainty_; }

 private:
  LukssParams lukssParams() const {
    const CogModulesConfig& m = cfg_.modules;
    return {.theta = m.theta,
            .knn = static_cast<int>(m.knn),
            .knnEps = static_cast<float>(m.knnEps),
            .ridge = static_cast<float>(m.ridge),
            .knnNonAnchor = m.knnNonAnchor};
  }
  void stage(const std::string& name, TensorRef t) {
    if (stages_) g_.output(name, t);
  }
  // key_proj and value_proj as one linear layer: output channels [0, d) keys, [d, 2d) values.
  TensorRef keyValueWeight(int64_t featureDim) {
    const int64_t d = cfg_.modules.attentionDim;
    std::vector<float> w = w_.floats("ugsca.key_proj.weight", {d, featureDim});
    const std::vector<float> v = w_.floats("ugsca.value_proj.weight", {d, featureDim});
    w.insert(w.end(), v.begin(), v.end());
    return g_.constant("ugsca.key_value.weight", HostTensor(Shape{2 * d, featureDim, 1, 1}, std::move(w)));
  }
  TensorRef keyValueBias() {
    const int64_t d = cfg_.modules.attentionDim;
    std::vector<float> b = w_.floats("ugsca.key_proj.bias", {d});
    const std::vector<float> v = w_.floats("ugsca.value_proj.bias", {d});
    b.insert(b.end(), v.begin(), v.end());
    return g_.constant("ugsca.key_value.bias", HostTensor(Shape{1, 2 * d, 1, 1}, std::move(b)));
  }

  Graph& g_;
  models::WeightReader& w_;
  models::IgevBuilder b_;
  const CogStereoConfig& cfg_;
  TensorRef features_, uncertainty_, anchorGraph_;
  bool stages_;
};

}  // namespace

Graph buildCogStereoGraph(const WeightStore& weights, const CogStereoConfig& cfg, int64_t height, int64_t width,
                          int64_t dav2Height, int64_t dav2Width, const CogStereoGraphOptions& options) {
  models::requireModelWeights(weights, cfg.expectedWeights(), cfg.name);
  Graph g;
  const bool tokens = cfg.modules.feature == CogModulesConfig::Feature::Tokens;
  const models::Dav2Parts dav2 =
      models::buildDav2(g, weights, "dav2.", cfg.dav2, g.input("dav2", {1, 3, dav2Height, dav2Width}),
                        tokens ? models::Dav2Extent::Tokens : models::Dav2Extent::Paths);
  if (options.stages) {
    for (size_t i = 0; i < dav2.tokens.size(); ++i)
      g.output("dav2_tokens_" + std::to_string(cfg.dav2.tappedBlocks[i]), dav2.tokens[i]);
    for (size_t i = 0; i < dav2.paths.size(); ++i) g.output("dav2_dpt_path_" + std::to_string(4 - i), dav2.paths[i]);
  }

  models::StoreReader store(weights);
  models::PrefixReader igevWeights(store, "igev.");
  CogStereoHooks hooks(g, store, cfg, tokens ? dav2.tokens.back() : dav2.paths.back(), options.stages);
  const models::IgevFrame frame = models::buildIgev(
      g, igevWeights, cfg.igev, height, width, {.iterations = options.iterations, .stages = options.stages}, &hooks);
  // The uncertainty at full resolution through the disparity's own upsampling weights, unscaled.
  auto u = g.contextUpsample(hooks.uncertainty(), frame.spxLogits, 1.0f, "uncertainty_up");
  if (g.shape(u).h != height || g.shape(u).w != width)
    u = g.crop(u, frame.top, frame.left, height, width, "uncertainty_crop");
  g.output("uncertainty", u);
  return g;
}

}  // namespace cogstereo
