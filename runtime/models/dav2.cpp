// Depth-Anything-V2 as a Graph, following docs/models.md §2.3 node for node.
#include "cogstereo/dav2.hpp"

#include "cogstereo/error.hpp"
#include "models/config_fields.hpp"
#include "models/dav2_graph.hpp"
#include "models/dav2_host.hpp"
#include "models/model_configs.hpp"
#include "models/weight_reader.hpp"
#include "weights/json.hpp"

namespace cogstereo {

namespace {

constexpr float kLayerNormEps = 1e-6f;
constexpr int64_t kHeadHidden = 32;  // output_conv2's hidden width, the same for every size

// Builds nodes with the checkpoint's key names, loading each weight as it is used.
class Builder {
 public:
  // prefix: prepended to every checkpoint key and node name (CogStereo's files hold DAv2 as "dav2.").
  Builder(Graph& g, const WeightStore& w, std::string prefix) : g_(g), w_(w), prefix_(std::move(prefix)) {}

  // The checkpoint tensor `key` as a constant of shape `as`.
  TensorRef constant(const std::string& key, const std::vector<int64_t>& stored, Shape as) {
    return g_.constant(prefix_ + key, w_.hostTensor(prefix_ + key, stored, as));
  }
  std::string node(const std::string& name) const { return prefix_ + name; }
  std::vector<float> floats(const std::string& key, const std::vector<int64_t>& shape) const {
    return w_.floats(prefix_ + key, shape);
  }

  TensorRef vec(const std::string& key, int64_t n) { return constant(key, {n}, Shape{1, n, 1, 1}); }
  TensorRef conv(TensorRef x, const std::string& key, int64_t cout, int64_t cin, int64_t k, Conv2dParams p,
                 ActivationSpec act = {}, bool bias = true) {
    auto wt = constant(key + ".weight", {cout, cin, k, k}, Shape{cout, cin, k, k});
    std::optional<TensorRef> b;
    if (bias) b = vec(key + ".bias", cout);
    return g_.conv2d(x, wt, b, p, act, node(key));
  }
  TensorRef linear(TensorRef x, const std::string& key, int64_t out, int64_t in, ActivationSpec act = {}) {
    auto wt = constant(key + ".weight", {out, in}, Shape{out, in, 1, 1});
    return g_.linear(x, wt, vec(key + ".bias", out), act, node(key));
  }
  TensorRef layerNorm(TensorRef x, const std::string& key, int64_t c) {
    return g_.layerNorm(x, vec(key + ".weight", c), vec(key + ".bias", c), kLayerNormEps, node(key));
  }
  // Pre-activation residual unit: x + conv2(relu(conv1(relu(x)))).
  TensorRef residualUnit(TensorRef x, const std::string& key, int64_t f) {
    auto a = g_.activation(x, {Activation::ReLU}, node(key + ".relu_in"));
    auto b = conv(a, key + ".conv1", f, f, 3, {.padH = 1, .padW = 1}, {Activation::ReLU});
    auto c = conv(b, key + ".conv2", f, f, 3, {.padH = 1, .padW = 1});
    return g_.add(c, x, node(key + ".add"));
  }
  // FeatureFusionBlock: (x + RCU1(skip)) -> RCU2 -> bilinear (align corners) -> 1x1.
  TensorRef fusion(TensorRef x, std::optional<TensorRef> skip, const std::string& key, int64_t f, int64_t outH,
                   int64_t outW) {
    if (skip) x = g_.add(x, residualUnit(*skip, key + ".resConfUnit1", f), node(key + ".skip_add"));
    x = residualUnit(x, key + ".resConfUnit2", f);
    x = g_.resize(x, outH, outW, ResizeMode::BilinearAlignCorners, node(key + ".resize"));
    return conv(x, key + ".out_conv", f, f, 1, {});
  }

  Graph& g_;
  const WeightStore& w_;
  std::string prefix_;
};

}  // namespace

Dav2Config Dav2Config::fromWeights(const WeightStore& weights) {
  const std::string& family = weights.metadataValue("family");
  const std::string& model = weights.metadataValue("model");
  if (family != "dav2")
    throw Error(ErrorKind::InvalidArgument,
                "weights '" + weights.path() + "' hold model '" + model +
                    "', expected a Depth-Anything-V2 model (dav2-vits, dav2-vitb, dav2-vitl)");
  return models::dav2ConfigFromJson(json::parse(weights.metadataValue("config")), model, weights.path());
}

Dav2Config models::dav2ConfigFromJson(const json::Value& c, const std::string& name, const std::string& p) {
  Dav2Config cfg;
  cfg.name = name;
  using models::intField;
  using models::intList;
  cfg.embedDim = intField(c, "embed_dim", p);
  cfg.depth = intField(c, "depth", p);
  cfg.heads = intField(c, "num_heads", p);
  cfg.mlpRatio = intField(c, "mlp_ratio", p);
  cfg.tappedBlocks = intList(c, "tapped_blocks", p);
  cfg.features = intField(c, "features", p);
  cfg.outChannels = intList(c, "out_channels", p);
  cfg.patchSize = intField(c, "patch_size", p);
  cfg.pretrainedGrid = intField(c, "pretrained_grid", p);
  if (cfg.tappedBlocks.size() != 4 || cfg.outChannels.size() != 4 || cfg.embedDim % cfg.heads || cfg.embedDim % 4)
    throw Error(ErrorKind::InvalidArgument, "weights '" + p + "': inconsistent DAv2 config");
  return cfg;
}

Dav2Config Dav2Config::builtin(const std::string& name) {
  Dav2Config c;
  c.name = name;
  if (name == "dav2-vits")
    c.embedDim = 384, c.depth = 12, c.heads = 6, c.tappedBlocks = {2, 5, 8, 11}, c.features = 64,
    c.outChannels = {48, 96, 192, 384};
  else if (name == "dav2-vitb")
    c.embedDim = 768, c.depth = 12, c.heads = 12, c.tappedBlocks = {2, 5, 8, 11}, c.features = 128,
    c.outChannels = {96, 192, 384, 768};
  else if (name == "dav2-vitl")
    c.embedDim = 1024, c.depth = 24, c.heads = 16, c.tappedBlocks = {4, 11, 17, 23}, c.features = 256,
    c.outChannels = {256, 512, 1024, 1024};
  else if (name == "dav2-tiny")
    c.embedDim = 32, c.depth = 4, c.heads = 2, c.tappedBlocks = {0, 1, 2, 3}, c.features = 16,
    c.outChannels = {8, 16, 32, 32}, c.pretrainedGrid = 4;
  else
    throw Error(ErrorKind::InvalidArgument,
                "unknown Depth-Anything-V2 model '" + name + "'; known: dav2-vits, dav2-vitb, dav2-vitl, dav2-tiny");
  return c;
}

std::string Dav2Config::toJson() const {
  auto list = [](const std::vector<int64_t>& v) {
    std::string s = "[";
    for (size_t i = 0; i < v.size(); ++i) s += (i ? ", " : "") + std::to_string(v[i]);
    return s + "]";
  };
  return "{\"depth\": " + std::to_string(depth) + ", \"embed_dim\": " + std::to_string(embedDim) +
         ", \"features\": " + std::to_string(features) + ", \"mlp_ratio\": " + std::to_string(mlpRatio) +
         ", \"num_heads\": " + std::to_string(heads) + ", \"out_channels\": " + list(outChannels) +
         ", \"patch_size\": " + std::to_string(patchSize) + ", \"pretrained_grid\": " + std::to_string(pretrainedGrid) +
         ", \"tapped_blocks\": " + list(tappedBlocks) + "}";
}

std::vector<ExpectedWeight> Dav2Config::expectedWeights() const {
  const int64_t C = embedDim, G = pretrainedGrid, F = features, hidden = C * mlpRatio;
  std::vector<ExpectedWeight> e = {{"pretrained.cls_token", {1, 1, C}},
                                   {"pretrained.pos_embed", {1, 1 + G * G, C}},
                                   {"pretrained.mask_token", {1, C}},
                                   {"pretrained.patch_embed.proj.weight", {C, 3, patchSize, patchSize}},
                                   {"pretrained.patch_embed.proj.bias", {C}},
                                   {"pretrained.norm.weight", {C}},
                                   {"pretrained.norm.bias", {C}}};
  for (int64_t b = 0; b < depth; ++b) {
    const std::string k = "pretrained.blocks." + std::to_string(b) + ".";
    for (const char* n : {"norm1", "norm2"}) {
      e.push_back({k + n + ".weight", {C}});
      e.push_back({k + n + ".bias", {C}});
    }
    e.push_back({k + "attn.qkv.weight", {3 * C, C}});
    e.push_back({k + "attn.qkv.bias", {3 * C}});
    e.push_back({k + "attn.proj.weight", {C, C}});
    e.push_back({k + "attn.proj.bias", {C}});
    e.push_back({k + "ls1.gamma", {C}});
    e.push_back({k + "ls2.gamma", {C}});
    e.push_back({k + "mlp.fc1.weight", {hidden, C}});
    e.push_back({k + "mlp.fc1.bias", {hidden}});
    e.push_back({k + "mlp.fc2.weight", {C, hidden}});
    e.push_back({k + "mlp.fc2.bias", {C}});
  }
  const std::string h = "depth_head.";
  for (int i = 0; i < 4; ++i) {
    e.push_back({h + "projects." + std::to_string(i) + ".weight", {outChannels[i], C, 1, 1}});
    e.push_back({h + "projects." + std::to_string(i) + ".bias", {outChannels[i]}});
  }
  const int64_t kernel[4] = {4, 2, 0, 3};
  for (int i : {0, 1, 3}) {
    e.push_back(
        {h + "resize_layers." + std::to_string(i) + ".weight", {outChannels[i], outChannels[i], kernel[i], kernel[i]}});
    e.push_back({h + "resize_layers." + std::to_string(i) + ".bias", {outChannels[i]}});
  }
  for (int i = 0; i < 4; ++i)
    e.push_back({h + "scratch.layer" + std::to_string(i + 1) + "_rn.weight", {F, outChannels[i], 3, 3}});
  for (int r = 1; r <= 4; ++r) {
    const std::string k = h + "scratch.refinenet" + std::to_string(r) + ".";
    e.push_back({k + "out_conv.weight", {F, F, 1, 1}});
    e.push_back({k + "out_conv.bias", {F}});
    for (const char* unit : {"resConfUnit1", "resConfUnit2"})
      for (const char* conv : {"conv1", "conv2"}) {
        e.push_back({k + unit + "." + conv + ".weight", {F, F, 3, 3}});
        e.push_back({k + unit + "." + conv + ".bias", {F}});
      }
  }
  e.push_back({h + "scratch.output_conv1.weight", {F / 2, F, 3, 3}});
  e.push_back({h + "scratch.output_conv1.bias", {F / 2}});
  e.push_back({h + "scratch.output_conv2.0.weight", {kHeadHidden, F / 2, 3, 3}});
  e.push_back({h + "scratch.output_conv2.0.bias", {kHeadHidden}});
  e.push_back({h + "scratch.output_conv2.2.weight", {1, kHeadHidden, 1, 1}});
  e.push_back({h + "scratch.output_conv2.2.bias", {1}});
  return e;
}

namespace models {

Dav2Parts buildDav2(Graph& g, const WeightStore& w, const std::string& prefix, const Dav2Config& cfg, TensorRef image,
                    Dav2Extent extent) {
  const Shape in = g.shape(image);
  const int64_t netH = in.h, netW = in.w;
  if (netH % cfg.patchSize || netW % cfg.patchSize || netH < cfg.patchSize || netW < cfg.patchSize)
    throw Error(ErrorKind::InvalidArgument, "network input " + std::to_string(netW) + "x" + std::to_string(netH) +
                                                " must be a multiple of the patch size " +
                                                std::to_string(cfg.patchSize));
  const int64_t C = cfg.embedDim, gh = netH / cfg.patchSize, gw = netW / cfg.patchSize, N = 1 + gh * gw;
  Builder b(g, w, prefix);
  Dav2Parts parts;

  // Tokens: patch embedding, class token first, positional table for this grid.
  auto patches = b.conv(image, "pretrained.patch_embed.proj", C, 3, cfg.patchSize,
                        {.strideH = static_cast<int>(cfg.patchSize), .strideW = static_cast<int>(cfg.patchSize)});
  auto cls = b.constant("pretrained.cls_token", {1, 1, C}, Shape{1, C, 1, 1});
  auto tokens = g.prependToken(patches, cls, b.node("tokens"));
  const std::vector<float> table =
      models::dav2PositionTable(b.floats("pretrained.pos_embed", {1, 1 + cfg.pretrainedGrid * cfg.pretrainedGrid, C}),
                                cfg.pretrainedGrid, C, gh, gw);
  HostTensor pos(Shape{1, C, 1, N});  // rows are tokens in the table, channels in the graph
  for (int64_t t = 0; t < N; ++t)
    for (int64_t c = 0; c < C; ++c) pos.at(0, c, 0, t) = table[static_cast<size_t>(t * C + c)];
  tokens = g.add(tokens, g.constant(b.node("pos_embed"), std::move(pos)), b.node("pos_embed"));

  for (int64_t blk = 0; blk <= cfg.tappedBlocks.back(); ++blk) {
    const std::string k = "pretrained.blocks." + std::to_string(blk) + ".";
    auto h = b.layerNorm(tokens, k + "norm1", C);
    auto qkv = b.linear(h, k + "attn.qkv", 3 * C, C);
    AttentionParams ap;
    ap.heads = static_cast<int>(cfg.heads);
    ap.dim = static_cast<int>(C);
    ap.kOffset = static_cast<int>(C);
    ap.vOffset = static_cast<int>(2 * C);
    auto attn = g.attention(qkv, qkv, qkv, ap, b.node(k + "attn"));
    attn = b.linear(attn, k + "attn.proj", C, C);
    tokens = g.add(tokens, g.mul(attn, b.vec(k + "ls1.gamma", C), b.node(k + "ls1")), b.node(k + "residual1"));
    h = b.layerNorm(tokens, k + "norm2", C);
    h = b.linear(h, k + "mlp.fc1", C * cfg.mlpRatio, C, {Activation::GELU});
    h = b.linear(h, k + "mlp.fc2", C, C * cfg.mlpRatio);
    tokens = g.add(tokens, g.mul(h, b.vec(k + "ls2.gamma", C), b.node(k + "ls2")), b.node(k + "residual2"));
    for (int64_t tap : cfg.tappedBlocks)
      if (tap == blk) {
        // Every tap goes through the same final LayerNorm; the class token is dropped.
        const std::string n = std::to_string(blk);
        auto normed = g.layerNorm(
            tokens,
            g.constant(b.node("norm.w." + n), w.hostTensor(prefix + "pretrained.norm.weight", {C}, Shape{1, C, 1, 1})),
            g.constant(b.node("norm.b." + n), w.hostTensor(prefix + "pretrained.norm.bias", {C}, Shape{1, C, 1, 1})),
            kLayerNormEps, b.node("pretrained.norm." + n));
        parts.tokens.push_back(g.tokensToImage(normed, 1, gh, gw, b.node("tokens_" + n)));
      }
  }
  if (extent == Dav2Extent::Tokens) return parts;

  // DPT head: reassemble at 4x, 2x, 1x and 1/2 of the patch grid, then fuse coarse to fine.
  const std::string hd = "depth_head.";
  const int64_t F = cfg.features;
  std::vector<TensorRef> rn;
  for (int i = 0; i < 4; ++i) {
    const int64_t o = cfg.outChannels[i];
    auto p = b.conv(parts.tokens[i], hd + "projects." + std::to_string(i), o, C, 1, {});
    const std::string rk = hd + "resize_layers." + std::to_string(i);
    if (i == 0 || i == 1) {
      const int k = i == 0 ? 4 : 2;
      auto wt = b.constant(rk + ".weight", {o, o, k, k}, Shape{o, o, k, k});
      p = g.convTranspose2d(p, wt, b.vec(rk + ".bias", o), {.strideH = k, .strideW = k}, {}, b.node(rk));
    } else if (i == 3) {
      p = b.conv(p, rk, o, o, 3, {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1});
    }
    rn.push_back(
        b.conv(p, hd + "scratch.layer" + std::to_string(i + 1) + "_rn", F, o, 3, {.padH = 1, .padW = 1}, {}, false));
  }
  const std::string sc = hd + "scratch.";
  auto sizeOf = [&](TensorRef t) { return g.shape(t); };
  auto path = b.fusion(rn[3], std::nullopt, sc + "refinenet4", F, sizeOf(rn[2]).h, sizeOf(rn[2]).w);
  parts.paths.push_back(path);
  path = b.fusion(path, rn[2], sc + "refinenet3", F, sizeOf(rn[1]).h, sizeOf(rn[1]).w);
  parts.paths.push_back(path);
  path = b.fusion(path, rn[1], sc + "refinenet2", F, sizeOf(rn[0]).h, sizeOf(rn[0]).w);
  parts.paths.push_back(path);
  path = b.fusion(path, rn[0], sc + "refinenet1", F, 2 * sizeOf(rn[0]).h, 2 * sizeOf(rn[0]).w);
  parts.paths.push_back(path);
  if (extent == Dav2Extent::Paths) return parts;

  auto out = b.conv(path, sc + "output_conv1", F / 2, F, 3, {.padH = 1, .padW = 1});
  out = g.resize(out, gh * cfg.patchSize, gw * cfg.patchSize, ResizeMode::BilinearAlignCorners, b.node("head_resize"));
  out = b.conv(out, sc + "output_conv2.0", kHeadHidden, F / 2, 3, {.padH = 1, .padW = 1}, {Activation::ReLU});
  parts.depth = b.conv(out, sc + "output_conv2.2", 1, kHeadHidden, 1, {}, {Activation::ReLU});
  return parts;
}

}  // namespace models

Graph buildDav2Graph(const WeightStore& w, const Dav2Config& cfg, int64_t netH, int64_t netW, int64_t outH,
                     int64_t outW, bool stages) {
  models::requireModelWeights(w, cfg.expectedWeights(), cfg.name);
  Graph g;
  const models::Dav2Parts parts =
      models::buildDav2(g, w, "", cfg, g.input("image", {1, 3, netH, netW}), models::Dav2Extent::Depth);
  if (stages) {
    for (size_t i = 0; i < parts.tokens.size(); ++i)
      g.output("tokens_" + std::to_string(cfg.tappedBlocks[i]), parts.tokens[i]);
    for (size_t i = 0; i < parts.paths.size(); ++i) g.output("dpt_path_" + std::to_string(4 - i), parts.paths[i]);
    g.output("depth_network", *parts.depth);
  }
  g.output("depth", g.resize(*parts.depth, outH, outW, ResizeMode::BilinearAlignCorners, "depth_resize"));
  return g;
}

DepthAnythingV2::DepthAnythingV2(Context& context, const std::string& weightsPath, int64_t imageH, int64_t imageW,
                                 int64_t inputSize, const CompileOptions& options)
    : imageH_(imageH), imageW_(imageW), inputSize_(inputSize) {
  if (inputSize < 14 || inputSize % 14)
    throw Error(ErrorKind::InvalidArgument,
                "input size " + std::to_string(inputSize) + " must be a positive multiple of 14 (the patch size)");
  const WeightStore weights(weightsPath);
  cfg_ = Dav2Config::fromWeights(weights);
  const auto [nh, nw] = models::dav2NetworkSize(imageH, imageW, inputSize);
  const Graph g = buildDav2Graph(weights, cfg_, nh, nw, imageH, imageW, false);
  exec_ = std::make_unique<Executor>(context, g, options);
}

HostTensor DepthAnythingV2::run(const Image8& image) {
  if (image.height != imageH_ || image.width != imageW_)
    throw Error(ErrorKind::InvalidArgument, "image is " + std::to_string(image.width) + "x" +
                                                std::to_string(image.height) + " but the model was built for " +
                                                std::to_string(imageW_) + "x" + std::to_string(imageH_));
  return exec_->run({{"image", models::dav2Preprocess(image, inputSize_)}}).at("depth");
}

}  // namespace cogstereo
