// IGEV-Stereo as a Graph, following docs/models.md §1.2 module for module, with the
// checkpoint's key names (upstream's, `module.` stripped); and Selective-IGEV, whose context and
// GRUs differ (§8).
#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"
#include "models/igev_builder.hpp"
#include "models/igev_graph.hpp"
#include "models/stereo_input.hpp"

namespace cogstereo {

namespace models {

namespace {

constexpr int64_t kGroups = 8;          // group-wise correlation groups; the 3-D nets are built for 8
constexpr int64_t kMatchChannels = 96;  // 48 Feature + 48 stem_4 channels at 1/4
constexpr int64_t kMaskChannels = 32;
constexpr ActivationSpec kReLU{Activation::ReLU};
constexpr ActivationSpec kReLU6{Activation::ReLU6};
constexpr Conv2dParams kSame3{.padH = 1, .padW = 1};

struct Features {
  std::vector<TensorRef> levels;  // 48 @1/4, 64 @1/8, 192 @1/16, 160 @1/32
  TensorRef stem2, stem4;
};

// timm mobilenetv2_100 stages 0..5 and IGEV's instance-norm U-Net neck, then stem_2 / stem_4.
Features features(IgevBuilder& b, TensorRef image, const std::string& side) {
  Graph& g = b.graph();
  const std::string f = "feature.";
  const std::string n = side + ".feature.";
  auto x = b.convBn(image, n + "conv_stem", f + "conv_stem", f + "bn1", 32, 3, 3,
                    {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}, kReLU6);
  {  // block0: depthwise separable 32 -> 16, no residual (channels differ)
    const std::string k = "block0.0.0.";
    x = b.convBn(x, n + k + "conv_dw", f + k + "conv_dw", f + k + "bn1", 32, 1, 3, {.padH = 1, .padW = 1, .groups = 32},
                 kReLU6);
    x = b.convBn(x, n + k + "conv_pw", f + k + "conv_pw", f + k + "bn2", 16, 32, 1, {}, {});
  }
  // Inverted residual stages: (key prefix, cin, cout, first stride, repeats).
  struct Stage {
    const char* key;
    int64_t cin, cout;
    int stride, repeats;
  };
  const Stage stages[] = {{"block1.0.", 16, 24, 2, 2},
                          {"block2.0.", 24, 32, 2, 3},
                          {"block3.0.", 32, 64, 2, 4},
                          {"block3.1.", 64, 96, 1, 3},
                          {"block4.0.", 96, 160, 2, 3}};
  std::vector<TensorRef> taps;  // after block1, block2, block3, block4
  for (const Stage& s : stages) {
    for (int r = 0; r < s.repeats; ++r) {
      const std::string k = s.key + std::to_string(r) + ".";
      const int64_t cin = r == 0 ? s.cin : s.cout, mid = 6 * cin;
      const int stride = r == 0 ? s.stride : 1;
      auto y = b.convBn(x, n + k + "conv_pw", f + k + "conv_pw", f + k + "bn1", mid, cin, 1, {}, kReLU6);
      y = b.convBn(y, n + k + "conv_dw", f + k + "conv_dw", f + k + "bn2", mid, 1, 3,
                   {.strideH = stride, .strideW = stride, .padH = 1, .padW = 1, .groups = static_cast<int>(mid)},
                   kReLU6);
      y = b.convBn(y, n + k + "conv_pwl", f + k + "conv_pwl", f + k + "bn3", s.cout, mid, 1, {}, {});
      x = stride == 1 && cin == s.cout ? g.add(x, y, n + k + "add") : y;
    }
    if (std::string(s.key) != "block3.0.") taps.push_back(x);
  }
  auto x16 = b.upConcat(taps[3], taps[2], n + "deconv32_16", f + "deconv32_16", 160, 96, false);
  auto x8 = b.upConcat(x16, taps[1], n + "deconv16_8", f + "deconv16_8", 192, 32, false);
  auto x4 = b.upConcat(x8, taps[0], n + "deconv8_4", f + "deconv8_4", 64, 24, false);
  x4 = b.convIn(x4, n + "conv4", f + "conv4.conv", 48, 48, 3, kSame3);

  Features out{{x4, x8, x16, taps[3]}, {}, {}};
  const Conv2dParams down{.strideH = 2, .strideW = 2, .padH = 1, .padW = 1};
  auto s2 = b.convIn(image, side + ".stem_2.0", "stem_2.0.conv", 32, 3, 3, down);
  out.stem2 = b.convIn(s2, side + ".stem_2.1", "stem_2.1", 32, 32, 3, kSame3, kReLU);
  auto s4 = b.convIn(out.stem2, side + ".stem_4.0", "stem_4.0.conv", 48, 32, 3, down);
  out.stem4 = b.convIn(s4, side + ".stem_4.1", "stem_4.1", 48, 48, 3, kSame3, kReLU);
  return out;
}

// cost_agg: the 3-D hourglass over the attended volume, gated by the left features.
TensorRef hourglass(IgevBuilder& b, TensorRef x, const std::vector<TensorRef>& feats) {
  Graph& g = b.graph();
  const std::string k = "cost_agg.";
  const int64_t c = kGroups;
  auto conv1 = b.conv3dBn(b.conv3dBn(x, k + "conv1.0", c, 2 * c, 3, 2), k + "conv1.1", 2 * c, 2 * c, 3, 1);
  conv1 = b.featureAtt(conv1, feats[1], k + "feature_att_8", 2 * c, 64);
  auto conv2 = b.conv3dBn(b.conv3dBn(conv1, k + "conv2.0", 2 * c, 4 * c, 3, 2), k + "conv2.1", 4 * c, 4 * c, 3, 1);
  conv2 = b.featureAtt(conv2, feats[2], k + "feature_att_16", 4 * c, 192);
  auto conv3 = b.conv3dBn(b.conv3dBn(conv2, k + "conv3.0", 4 * c, 6 * c, 3, 2), k + "conv3.1", 6 * c, 6 * c, 3, 1);
  conv3 = b.featureAtt(conv3, feats[3], k + "feature_att_32", 6 * c, 160);

  auto up = b.deconv3d(conv3, k + "conv3_up", 6 * c, 4 * c, true);
  conv2 = g.concat({up, conv2}, k + "cat_16");
  conv2 = b.conv3dBn(conv2, k + "agg_0.0", 8 * c, 4 * c, 1, 1);
  conv2 = b.conv3dBn(conv2, k + "agg_0.1", 4 * c, 4 * c, 3, 1);
  conv2 = b.conv3dBn(conv2, k + "agg_0.2", 4 * c, 4 * c, 3, 1);
  conv2 = b.featureAtt(conv2, feats[2], k + "feature_att_up_16", 4 * c, 192);

  up = b.deconv3d(conv2, k + "conv2_up", 4 * c, 2 * c, true);
  conv1 = g.concat({up, conv1}, k + "cat_8");
  conv1 = b.conv3dBn(conv1, k + "agg_1.0", 4 * c, 2 * c, 1, 1);
  conv1 = b.conv3dBn(conv1, k + "agg_1.1", 2 * c, 2 * c, 3, 1);
  conv1 = b.conv3dBn(conv1, k + "agg_1.2", 2 * c, 2 * c, 3, 1);
  conv1 = b.featureAtt(conv1, feats[1], k + "feature_att_up_8", 2 * c, 64);
  return b.deconv3d(conv1, k + "conv1_up", 2 * c, kGroups, false);  // no BatchNorm, no activation
}

// MultiBasicEncoder on the left image: per level (1/4, 1/8, 1/16) the raw net and inp heads,
// with tanh / relu fused into their convs.
std::vector<std::pair<TensorRef, TensorRef>> contextEncoder(IgevBuilder& b, TensorRef image, const IgevConfig& cfg) {
  const std::string k = "cnet.";
  const int64_t h = cfg.hiddenDim;
  const int64_t c1 = cfg.contextDims[0], c2 = cfg.contextDims[1], c3 = cfg.contextDims[2];
  auto x = b.convBn(image, k + "conv1", k + "conv1", k + "norm1", c1, 3, 7, {.padH = 3, .padW = 3}, kReLU, true);
  x = b.residualBlock(x, k + "layer1.0", c1, c1, 1);
  x = b.residualBlock(x, k + "layer1.1", c1, c1, 1);
  x = b.residualBlock(x, k + "layer2.0", c1, c2, 2);
  x = b.residualBlock(x, k + "layer2.1", c2, c2, 1);
  x = b.residualBlock(x, k + "layer3.0", c2, c3, 2);
  x = b.residualBlock(x, k + "layer3.1", c3, c3, 1);
  std::vector<std::pair<TensorRef, TensorRef>> levels;
  levels.push_back(b.contextHeads(x, k + "outputs04", c3, h, true));
  x = b.residualBlock(b.residualBlock(x, k + "layer4.0", c3, c3, 2), k + "layer4.1", c3, c3, 1);
  levels.push_back(b.contextHeads(x, k + "outputs08", c3, h, true));
  x = b.residualBlock(b.residualBlock(x, k + "layer5.0", c3, c3, 2), k + "layer5.1", c3, c3, 1);
  levels.push_back(b.contextHeads(x, k + "outputs16", c3, h, false));
  return levels;
}

// MotionEncoder: 127 channels from the geometry features and the disparity, then the disparity.
TensorRef motionEncoder(IgevBuilder& b, TensorRef disp, TensorRef geo, const IgevConfig& cfg, const std::string& n) {
  Graph& g = b.graph();
  const std::string k = "update_block.encoder.";
  auto c = b.conv(geo, n + "convc1", k + "convc1", 64, cfg.geometryChannels(), 1, {}, kReLU);
  c = b.conv(c, n + "convc2", k + "convc2", 64, 64, 3, kSame3, kReLU);
  auto d = b.conv(disp, n + "convd1", k + "convd1", 64, 1, 7, {.padH = 3, .padW = 3}, kReLU);
  d = b.conv(d, n + "convd2", k + "convd2", 64, 64, 3, kSame3, kReLU);
  auto m = b.conv(g.concat({c, d}, n + "cat_cd"), n + "conv", k + "conv", 127, 128, 3, kSame3, kReLU);
  return g.concat({m, disp}, n + "motion");
}

// Selective-IGEV's context at one level: inp * cam(inp), cam = sigmoid(fc(avg) + fc(max)) with fc
// a bias-free 1x1 bottleneck of a sixteenth of the width; and the spatial attention, sigmoid of a
// bias-free 7x7 conv over the attended context's channel mean and max.
std::pair<TensorRef, TensorRef> selectiveContext(IgevBuilder& b, TensorRef inp, int64_t h, const std::string& n) {
  Graph& g = b.graph();
  const int64_t mid = h / 16;
  auto fc = [&](TensorRef pooled, const std::string& which) {
    auto y = b.conv(pooled, n + "cam.fc.0." + which, "cam.fc.0", mid, h, 1, {}, kReLU, false);
    return b.conv(y, n + "cam.fc.2." + which, "cam.fc.2", h, mid, 1, {}, {}, false);
  };
  auto gate = g.add(fc(g.reduce(inp, ReduceOp::Mean, ReduceAxes::Spatial, n + "cam.avg"), "avg"),
                    fc(g.reduce(inp, ReduceOp::Max, ReduceAxes::Spatial, n + "cam.max"), "max"), n + "cam.sum");
  auto attended = g.mul(inp, g.activation(gate, {Activation::Sigmoid}, n + "cam"), n + "inp");
  auto pooled = g.concat({g.reduce(attended, ReduceOp::Mean, ReduceAxes::Channels, n + "sam.mean"),
                          g.reduce(attended, ReduceOp::Max, ReduceAxes::Channels, n + "sam.max")},
                         n + "sam.pooled");
  auto att = b.conv(pooled, n + "sam", "sam.samconv", 1, 2, 7, {.padH = 3, .padW = 3}, {Activation::Sigmoid}, false);
  return {attended, att};
}

int64_t channelsOf(const Graph& g, const std::vector<TensorRef>& x) {
  int64_t c = 0;
  for (TensorRef t : x) c += g.shape(t).c;
  return c;
}

}  // namespace

StereoFrame buildIgev(Graph& g, WeightReader& weights, const IgevConfig& cfg, int64_t height, int64_t width,
                      const IgevGraphOptions& options, StereoHooks* hooks) {
  StereoHooks noHooks;
  if (!hooks) hooks = &noHooks;
  if (height < kIgevMinSide || width < kIgevMinSide)
    throw Error(ErrorKind::InvalidArgument, "image " + std::to_string(width) + "x" + std::to_string(height) +
                                                " is too small for IGEV: both sides must be at least " +
                                                std::to_string(kIgevMinSide) + " pixels");
  if (options.iterations < 1)
    throw Error(ErrorKind::InvalidArgument, "iterations must be at least 1, got " + std::to_string(options.iterations));
  IgevBuilder b(g, weights);
  auto stage = [&](const std::string& name, TensorRef t) {
    if (options.stages) g.output(name, t);
  };
  const StereoInput input = stereoInput(g, height, width);
  const TensorRef images[2] = {input.left, input.right};

  Features fl = features(b, images[0], "left"), fr = features(b, images[1], "right");
  for (int i = 0; i < 4; ++i) {
    stage("features_left." + std::to_string(i), fl.levels[i]);
    stage("features_right." + std::to_string(i), fr.levels[i]);
  }
  stage("stem_2_left", fl.stem2);
  stage("stem_4_left", fl.stem4);
  stage("stem_2_right", fr.stem2);
  stage("stem_4_right", fr.stem4);
  auto left0 = g.concat({fl.levels[0], fl.stem4}, "left.features_0");
  auto right0 = g.concat({fr.levels[0], fr.stem4}, "right.features_0");
  auto match = [&](TensorRef x, const std::string& side) {
    auto y = b.convIn(x, side + ".conv", "conv.conv", kMatchChannels, kMatchChannels, 3, kSame3);
    return b.conv(y, side + ".desc", "desc", kMatchChannels, kMatchChannels, 1, {});
  };
  auto matchL = match(left0, "left"), matchR = match(right0, "right");
  stage("match_left", matchL);
  stage("match_right", matchR);

  auto gwc = g.gwcVolume(matchL, matchR, static_cast<int>(kGroups), static_cast<int>(cfg.disparities()), "gwc_volume");
  stage("gwc_volume", gwc);
  auto attended = b.featureAtt(b.conv3dBn(gwc, "corr_stem", kGroups, kGroups, 3, 1), left0, "corr_feature_att", kGroups,
                               kMatchChannels);
  stage("gwc_attended", attended);
  const std::vector<TensorRef> featsLeft = {left0, fl.levels[1], fl.levels[2], fl.levels[3]};
  auto geoVolume = hourglass(b, attended, featsLeft);
  stage("geo_volume", geoVolume);
  auto logits = g.conv3d(geoVolume, b.weight("classifier.weight", {1, kGroups, 3, 3, 3}), std::nullopt,
                         {.stride = 1, .pad = 1}, {}, "classifier");
  stage("cost_logits", logits);
  hooks->onCost(logits);
  auto disp = g.disparityRegression(logits, "init_disp");
  stage("init_disp", disp);

  const auto heads = contextEncoder(b, images[0], cfg);
  // Per level: IGEV's cz, cr, cq as one tensor; Selective-IGEV's attended context and attention.
  std::vector<TensorRef> net, context, inp, att;
  for (size_t l = 0; l < heads.size(); ++l) {
    const std::string level = std::to_string(l);
    net.push_back(heads[l].first);
    stage("net." + level, heads[l].first);
    stage("inp." + level, heads[l].second);
    if (cfg.selective) {
      const TensorRef features = l == 0 ? hooks->onFinestContextInput(heads[0].second) : heads[l].second;
      const auto [attended, attention] = selectiveContext(b, features, cfg.hiddenDim, "context" + level + ".");
      inp.push_back(attended);
      att.push_back(attention);
      stage("context." + level + ".0", attended);
      stage("context." + level + ".1", attention);
      continue;
    }
    const std::string k = "context_zqr_convs." + level;
    context.push_back(b.conv(heads[l].second, k, k, 3 * cfg.hiddenDim, cfg.hiddenDim, 3, kSame3));
    if (l == 0) context.back() = hooks->onFinestContext(context.back());
    stage("context." + level, context.back());
  }
  g.mark("features");

  auto corr = g.allPairsCorrelation(matchL, matchR, "all_pairs_corr");
  stage("all_pairs_corr", corr);
  const int64_t h = cfg.hiddenDim;
  TensorRef maskFeat;
  for (int it = 0; it < options.iterations; ++it) {
    const std::string n = "iter" + std::to_string(it) + ".";
    // Level l's GRU on inputs x: IGEV's ConvGRU with the level's context; Selective-IGEV's
    // Selective Recurrent Unit, whose GRUs also read the attended context, first.
    auto gru = [&](size_t l, std::vector<TensorRef> x, const std::string& name) {
      const std::string key = "update_block." + name;
      if (!cfg.selective) return b.convGru(net[l], context[l], x, n + name, key, h, channelsOf(g, x));
      x.insert(x.begin(), inp[l]);
      const int64_t cin = channelsOf(g, x);
      auto small = b.convGru(net[l], std::nullopt, x, n + name + ".small", key + ".small_gru", h, cin, 1);
      auto large = b.convGru(net[l], std::nullopt, x, n + name + ".large", key + ".large_gru", h, cin, 3);
      return g.blend(small, large, att[l], n + name);
    };
    auto geo = g.geometryLookup(geoVolume, corr, disp, static_cast<int>(cfg.corrLevels),
                                static_cast<int>(cfg.corrRadius), n + "geo_feat");
    if (it == 0) stage("geo_feat_0", geo);
    // gru16 (old net08), gru08 (new net16, old net04), motion, gru04 (new net08).
    const Shape s08 = g.shape(net[1]), s04 = g.shape(net[0]);
    net[2] = gru(2, {g.avgPool2d(net[1], 3, 2, 1, n + "pool_08")}, "gru16");
    net[1] = gru(1,
                 {g.avgPool2d(net[0], 3, 2, 1, n + "pool_04"),
                  g.resize(net[2], s08.h, s08.w, ResizeMode::BilinearAlignCorners, n + "interp_16")},
                 "gru08");
    auto motion = motionEncoder(b, disp, geo, cfg, n + "encoder.");
    net[0] =
        gru(0, {motion, g.resize(net[1], s04.h, s04.w, ResizeMode::BilinearAlignCorners, n + "interp_08")}, "gru04");
    auto hidden = b.conv(net[0], n + "disp_head.conv1", "update_block.disp_head.conv1", 256, h, 3, kSame3, kReLU);
    auto delta = b.conv(hidden, n + "disp_head.conv2", "update_block.disp_head.conv2", 1, 256, 3, kSame3);
    auto summed = g.add(disp, delta, n + "disp");
    // A sum over every iteration: in fp16 its step at 100 px would be 0.06 px.
    g.keepFp32(summed);
    disp = hooks->onIteration(it, summed, disp);
    stage("disp_iter_" + std::to_string(it), disp);
    // Upstream computes it every iteration; only the last is used. Selective-IGEV scales it by
    // 0.25, folded into the conv (relu commutes with it).
    const std::string maskKey = "update_block.mask_feat_4.0";
    if (it + 1 == options.iterations)
      maskFeat = cfg.selective ? b.convScaled(net[0], n + "mask_feat_4", maskKey, kMaskChannels, kMaskChannels, h, 3,
                                              0.25f, kReLU)
                               : b.conv(net[0], n + "mask_feat_4", maskKey, kMaskChannels, h, 3, kSame3, kReLU);
    g.mark("iteration " + std::to_string(it + 1));
  }
  stage("mask_feat", maskFeat);

  auto spx = b.upConcat(maskFeat, fl.stem2, "spx_2_gru", "spx_2_gru", kMaskChannels, 32, true);
  auto spxLogits = g.convTranspose2d(spx, b.weight("spx_gru.0.weight", {64, 9, 4, 4}), b.vec("spx_gru.0.bias", 9),
                                     {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}, {}, "spx_gru");
  auto up = g.contextUpsample(disp, spxLogits, 4.0f, "disp_up");
  stage("disp_up", up);
  up = input.crop(g, up, "crop");
  g.output("disparity", up);
  return {input, spxLogits};
}

}  // namespace models

Graph buildIgevGraph(const WeightStore& weights, const IgevConfig& cfg, int64_t height, int64_t width,
                     const IgevGraphOptions& options) {
  models::requireModelWeights(weights, cfg.expectedWeights(), cfg.name);
  Graph g;
  models::StoreReader reader(weights);
  models::buildIgev(g, reader, cfg, height, width, options);
  return g;
}

}  // namespace cogstereo
