// RAFT-Stereo as a Graph, following docs/models.md §6.2 and §8 module for module, with the
// checkpoints' key names (upstream's, `module.` stripped). The disparity field is kept as the
// disparity d = -flow_x: the correlation is sampled at x - d, as IGEV's lookup does, and the
// flow the motion encoder reads is (-d, 0).
#include <algorithm>

#include "cogstereo/error.hpp"
#include "cogstereo/raft_stereo.hpp"
#include "models/igev_builder.hpp"
#include "models/raft_stereo_graph.hpp"
#include "models/stereo_input.hpp"

namespace cogstereo {

namespace models {

namespace {

constexpr int64_t kFeatureChannels = 256;  // the matching features, whatever the GRU width
constexpr int64_t kTrunkChannels = 128;    // layer3 and below, in both encoders
constexpr int64_t kMotionChannels = 128;   // the motion encoder's output, with the flow
constexpr int64_t kHeadChannels = 256;     // the flow and mask heads' hidden width
constexpr ActivationSpec kReLU{Activation::ReLU};
constexpr Conv2dParams kSame3{.padH = 1, .padW = 1};

// The 7x7 conv and layers 1-3 both encoders share (upstream's BasicEncoder and
// MultiBasicEncoder): 1/2^downsample after layer3. `instanceNorm`: the feature net's norms.
TensorRef trunk(IgevBuilder& b, TensorRef image, const std::string& key, const std::string& node, int64_t downsample,
                bool instanceNorm) {
  const int s1 = downsample > 2 ? 2 : 1, s2 = downsample > 1 ? 2 : 1;
  const Conv2dParams stem{.strideH = s1, .strideW = s1, .padH = 3, .padW = 3};
  auto x = instanceNorm ? b.convIn(image, node + "conv1", key + "conv1", 64, 3, 7, stem, kReLU, true)
                        : b.convBn(image, node + "conv1", key + "conv1", key + "norm1", 64, 3, 7, stem, kReLU, true);
  struct Stage {
    const char* name;
    int64_t cin, cout;
    int stride;
  };
  const Stage stages[] = {{"layer1", 64, 64, 1}, {"layer2", 64, 96, s2}, {"layer3", 96, kTrunkChannels, 2}};
  for (const Stage& s : stages) {
    const std::string k = key + s.name;
    const std::string n = node + s.name;
    x = b.residualBlock(x, k + ".0", s.cin, s.cout, s.stride, instanceNorm, n + ".0");
    x = b.residualBlock(x, k + ".1", s.cout, s.cout, 1, instanceNorm, n + ".1");
  }
  return x;
}

// The context net's (net, inp) heads per GRU level from its trunk output at 1/2^downsample;
// upstream names the levels outputs08, outputs16, outputs32 whatever the resolution.
std::vector<std::pair<TensorRef, TensorRef>> contextLevels(IgevBuilder& b, TensorRef x, int64_t levels,
                                                           int64_t hidden) {
  const std::string k = "cnet.";
  const int64_t c = kTrunkChannels;
  std::vector<std::pair<TensorRef, TensorRef>> heads;
  heads.push_back(b.contextHeads(x, k + "outputs08", c, hidden, true));
  const char* layers[] = {"layer4", "layer5"};
  const char* outputs[] = {"outputs16", "outputs32"};
  for (int64_t l = 1; l < levels; ++l) {
    const std::string layer = k + layers[l - 1];
    x = b.residualBlock(b.residualBlock(x, layer + ".0", c, c, 2), layer + ".1", c, c, 1);
    heads.push_back(b.contextHeads(x, k + outputs[l - 1], c, hidden, l == 1));
  }
  return heads;
}

// BasicMotionEncoder: 126 channels from the correlation taps and the flow, then the flow.
TensorRef motionEncoder(IgevBuilder& b, TensorRef flow, TensorRef corr, const RaftStereoConfig& cfg,
                        const std::string& n) {
  Graph& g = b.graph();
  const std::string k = "update_block.encoder.";
  auto c = b.conv(corr, n + "convc1", k + "convc1", 64, cfg.correlationChannels(), 1, {}, kReLU);
  c = b.conv(c, n + "convc2", k + "convc2", 64, 64, 3, kSame3, kReLU);
  auto f = b.conv(flow, n + "convf1", k + "convf1", 64, 2, 7, {.padH = 3, .padW = 3}, kReLU);
  f = b.conv(f, n + "convf2", k + "convf2", 64, 64, 3, kSame3, kReLU);
  auto m = b.conv(g.concat({c, f}, n + "cat_cf"), n + "conv", k + "conv", kMotionChannels - 2, 128, 3, kSame3, kReLU);
  return g.concat({m, flow}, n + "motion");
}

// Upstream's GRU names count from 1/8 whatever the resolution: gru08 is the finest level.
const char* const kGruKeys[3] = {"update_block.gru08", "update_block.gru16", "update_block.gru32"};

// The GRUs of the coarser levels: gru32 (with 3 levels) then gru16 (from 2), each fed the pooled
// finer state and the coarser one interpolated to its size. `levels` is how many coarse levels
// to run, counted from the coarsest: the slow-fast schedule's first pass runs only gru32.
void coarseGrus(IgevBuilder& b, std::vector<TensorRef>& net, const std::vector<TensorRef>& context,
                const RaftStereoConfig& cfg, int levels, const std::string& n) {
  Graph& g = b.graph();
  const int64_t h = cfg.hiddenDim;
  if (cfg.gruLevels == 3)
    net[2] =
        b.convGru(net[2], context[2], {g.avgPool2d(net[1], 3, 2, 1, n + "pool_16")}, n + "gru32", kGruKeys[2], h, h);
  if (levels < 2 || cfg.gruLevels < 2) return;
  std::vector<TensorRef> x = {g.avgPool2d(net[0], 3, 2, 1, n + "pool_08")};
  if (cfg.gruLevels == 3) {
    const Shape s = g.shape(net[1]);
    x.push_back(g.resize(net[2], s.h, s.w, ResizeMode::BilinearAlignCorners, n + "interp_32"));
  }
  net[1] = b.convGru(net[1], context[1], x, n + "gru16", kGruKeys[1], h, h * static_cast<int64_t>(x.size()));
}

// A {1, 1, 1, 1} constant, broadcast by a multiply.
TensorRef scalar(IgevBuilder& b, const std::string& key, float v) {
  return b.constant(key, HostTensor({1, 1, 1, 1}, v));
}

}  // namespace

StereoFrame buildRaftStereo(Graph& g, WeightReader& weights, const RaftStereoConfig& cfg, int64_t height, int64_t width,
                            const IgevGraphOptions& options, StereoHooks* hooks) {
  StereoHooks noHooks;
  if (!hooks) hooks = &noHooks;
  if (height < kRaftStereoMinSide || width < kRaftStereoMinSide)
    throw Error(ErrorKind::InvalidArgument, "image " + std::to_string(width) + "x" + std::to_string(height) +
                                                " is too small for RAFT-Stereo: both sides must be at least " +
                                                std::to_string(kRaftStereoMinSide) + " pixels");
  if (options.iterations < 1)
    throw Error(ErrorKind::InvalidArgument, "iterations must be at least 1, got " + std::to_string(options.iterations));
  const StereoInput input = stereoInput(g, height, width);
  if ((input.paddedWidth / cfg.factor()) >> (cfg.corrLevels - 1) < 1)
    throw Error(ErrorKind::InvalidArgument, "image " + std::to_string(width) + "x" + std::to_string(height) +
                                                " is too narrow for '" + cfg.name + "': its " +
                                                std::to_string(cfg.corrLevels) + " correlation levels at 1/" +
                                                std::to_string(cfg.factor()) + " need a width of at least " +
                                                std::to_string(cfg.factor() << (cfg.corrLevels - 1)) + " pixels");
  IgevBuilder b(g, weights);
  auto stage = [&](const std::string& name, TensorRef t) {
    if (options.stages) g.output(name, t);
  };
  const TensorRef images[2] = {input.left, input.right};

  const int64_t h = cfg.hiddenDim;
  std::vector<std::pair<TensorRef, TensorRef>> heads;
  TensorRef fmaps[2];
  const char* sides[2] = {"left.", "right."};
  if (cfg.sharedBackbone) {  // one trunk for both: its features go through conv2 to matching features
    for (int i = 0; i < 2; ++i) {
      auto x = trunk(b, images[i], "cnet.", std::string(sides[i]) + "cnet.", cfg.downsample, false);
      if (i == 0) heads = contextLevels(b, x, cfg.gruLevels, h);
      x = b.residualBlock(x, "conv2.0", kTrunkChannels, kTrunkChannels, 1, true, std::string(sides[i]) + "conv2.0");
      fmaps[i] = b.conv(x, std::string(sides[i]) + "conv2.1", "conv2.1", kFeatureChannels, kTrunkChannels, 3, kSame3);
    }
  } else {
    heads = contextLevels(b, trunk(b, images[0], "cnet.", "cnet.", cfg.downsample, false), cfg.gruLevels, h);
    for (int i = 0; i < 2; ++i) {
      auto x = trunk(b, images[i], "fnet.", std::string(sides[i]) + "fnet.", cfg.downsample, true);
      fmaps[i] = b.conv(x, std::string(sides[i]) + "fnet.conv2", "fnet.conv2", kFeatureChannels, kTrunkChannels, 1, {});
    }
  }
  stage("fmap_left", fmaps[0]);
  stage("fmap_right", fmaps[1]);

  // The correlation / sqrt(256), as upstream's CorrBlock1D: a power of two, so exact.
  auto corr = g.mul(g.allPairsCorrelation(fmaps[0], fmaps[1], "all_pairs_corr.dot"),
                    scalar(b, "corr_scale", 1.0f / 16.0f), "all_pairs_corr");
  stage("all_pairs_corr", corr);
  const Shape s0 = g.shape(heads[0].first);
  auto zeros = b.constant("zero_plane", HostTensor({1, 1, s0.h, s0.w}, 0.0f));
  auto lookup = [&](TensorRef disp, const std::string& name) {
    return g.correlationLookup(corr, disp, static_cast<int>(cfg.corrLevels), static_cast<int>(cfg.corrRadius), name);
  };
  // The first iteration's lookup, at disparity 0, is RAFT-Stereo's cost volume: taken before
  // the context, as the reference does, so that a hook can read it first.
  const TensorRef firstTaps = lookup(zeros, "iter0.corr");
  stage("corr_0", firstTaps);
  hooks->onCost(firstTaps);

  std::vector<TensorRef> net, context;
  for (size_t l = 0; l < heads.size(); ++l) {
    net.push_back(heads[l].first);
    const std::string k = "context_zqr_convs." + std::to_string(l);
    context.push_back(b.conv(heads[l].second, k, k, 3 * h, h, 3, kSame3));
    if (l == 0) context.back() = hooks->onFinestContext(context.back());
    stage("net." + std::to_string(l), heads[l].first);
    stage("inp." + std::to_string(l), heads[l].second);
    stage("context." + std::to_string(l), context.back());
  }
  g.mark("features");

  auto minusOne = scalar(b, "minus_one", -1.0f);
  TensorRef disp = zeros, mask;
  for (int it = 0; it < options.iterations; ++it) {
    const std::string n = "iter" + std::to_string(it) + ".";
    auto taps = it == 0 ? firstTaps : lookup(disp, n + "corr");
    auto flow = g.concat({g.mul(disp, minusOne, n + "flow_x"), zeros}, n + "flow");
    if (cfg.slowFast) {
      if (cfg.gruLevels == 3) coarseGrus(b, net, context, cfg, 1, n + "slow32.");
      if (cfg.gruLevels >= 2) coarseGrus(b, net, context, cfg, 2, n + "slow16.");
    }
    coarseGrus(b, net, context, cfg, 2, n);
    std::vector<TensorRef> x = {motionEncoder(b, flow, taps, cfg, n + "encoder.")};
    if (cfg.gruLevels >= 2)
      x.push_back(g.resize(net[1], s0.h, s0.w, ResizeMode::BilinearAlignCorners, n + "interp_16"));
    net[0] =
        b.convGru(net[0], context[0], x, n + "gru08", kGruKeys[0], h, kMotionChannels + (cfg.gruLevels >= 2 ? h : 0));
    auto hidden =
        b.conv(net[0], n + "flow_head.conv1", "update_block.flow_head.conv1", kHeadChannels, h, 3, kSame3, kReLU);
    // The x row of the flow step, negated: the disparity's step.
    auto step =
        b.convScaled(hidden, n + "flow_head.conv2", "update_block.flow_head.conv2", 2, 1, kHeadChannels, 3, -1.0f);
    auto summed = g.add(disp, step, n + "disp");
    g.keepFp32(summed);  // a sum over every iteration, as IGEV's
    disp = hooks->onIteration(it, summed, disp);
    stage("disp_iter_" + std::to_string(it), disp);
    if (it + 1 == options.iterations) {  // upstream computes it every iteration; only the last is used
      auto m = b.conv(net[0], n + "mask.0", "update_block.mask.0", kHeadChannels, h, 3, kSame3, kReLU);
      const int64_t logits = 9 * cfg.factor() * cfg.factor();
      mask = b.convScaled(m, n + "mask.2", "update_block.mask.2", logits, logits, kHeadChannels, 1, 0.25f);
    }
    g.mark("iteration " + std::to_string(it + 1));
  }
  stage("up_mask", mask);
  const int f = static_cast<int>(cfg.factor());
  auto up = g.convexUpsample(disp, mask, f, static_cast<float>(f), "disp_up");
  stage("disp_up", up);
  up = input.crop(g, up, "crop");
  g.output("disparity", up);
  return {input, mask, f};
}

std::vector<ExpectedWeight> raftStereoKeys(const RaftStereoConfig& cfg) {
  KeyRecorder recorder;
  {
    Graph g;
    const int64_t side = std::max(kRaftStereoMinSide, cfg.factor() << (cfg.corrLevels - 1));
    buildRaftStereo(g, recorder, cfg, side, side, {.iterations = 1});
  }
  // The modules of the GRU levels the configuration does not run: upstream builds every context
  // head and GRU, and the checkpoints hold them.
  Graph g;
  IgevBuilder b(g, recorder);
  const int64_t h = cfg.hiddenDim, c = kTrunkChannels;
  const auto dummy = [&](const char* name, int64_t channels) { return g.input(name, {1, channels, 4, 4}); };
  if (cfg.gruLevels < 3) {
    const TensorRef state = dummy("h", h), ctx = dummy("context", 3 * h), x = dummy("x", h);
    const TensorRef trunkOut = dummy("trunk", c);
    auto stage = [&](const std::string& layer) {
      b.residualBlock(b.residualBlock(trunkOut, layer + ".0", c, c, 2), layer + ".1", c, c, 1);
    };
    if (cfg.gruLevels < 2) {
      stage("cnet.layer4");
      b.contextHeads(trunkOut, "cnet.outputs16", c, h, true);
      b.convGru(state, ctx, {x}, "gru16", kGruKeys[1], h, h);  // gru16's input: the pooled finer state alone
    }
    stage("cnet.layer5");
    b.contextHeads(trunkOut, "cnet.outputs32", c, h, false);
    b.convGru(state, ctx, {x}, "gru32", kGruKeys[2], h, h);
  }
  std::vector<ExpectedWeight> keys = recorder.keys();
  // Upstream registers each projecting block's BatchNorm twice, as norm3 and downsample.1.
  for (const char* layer : {"layer2", "layer3", "layer4", "layer5"})
    for (const char* field : {".weight", ".bias", ".running_mean", ".running_var"})
      keys.push_back({std::string("cnet.") + layer + ".0.norm3" + field, {std::string(layer) == "layer2" ? 96 : c}});
  return keys;
}

}  // namespace models

Graph buildRaftStereoGraph(const WeightStore& weights, const RaftStereoConfig& cfg, int64_t height, int64_t width,
                           const IgevGraphOptions& options) {
  models::requireModelWeights(weights, cfg.expectedWeights(), cfg.name);
  Graph g;
  models::StoreReader reader(weights);
  models::buildRaftStereo(g, reader, cfg, height, width, options);
  return g;
}

}  // namespace cogstereo
