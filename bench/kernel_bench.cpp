// Kernel benchmark: GFLOPS from GPU timestamps for the GEMM shapes of a ViT-S block, the
// 3x3 convolutions that dominate IGEV (implicit GEMM and Winograd), the transposed convolutions
// of DAv2 and IGEV, IGEV's 3-D cost-volume convolutions (--only 3d) and its stereo ops (all-pairs
// correlation, geometry lookup, gwc volume, disparity regression), CogStereo's LU-KSS, the fused attention of
// DAv2-S and CogStereo's UG-SCA and IGEV's instance norms, each a one-node graph; for the
// memory-bound ops of IGEV's update loop, GB/s instead. The time of an empty dispatch, measured
// the same way in the same run, is reported beside them (uVkCompute's practice).
//   cogstereo-bench-kernels [--device N|NAME] [--reps N] [--shared on|off] [--subgroup on|off] [--only TEXT]
// --only runs the cases whose name contains TEXT (e.g. "attention"); --subgroup off keeps wide
// pointwise layers (Winograd's GEMM, linear layers) on conv_gemm instead of gemm_subgroup.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "cogstereo/cogstereo.hpp"

using namespace cogstereo;

namespace {

struct Case {
  const char* name;
  Shape input, weight;
  Conv2dParams params;
};

struct AttentionCase {
  const char* name;
  int64_t queries, keys;
  AttentionParams params;
  bool fusedQkv;  // q, k, v at channel offsets of one {1, 3 dim, 1, N} tensor, as ViT's qkv layer gives
};

struct TransposedCase {
  const char* name;
  Shape input, weight;  // weight {Cin, Cout, KH, KW}
  ConvTranspose2dParams params;
};

// IGEV's cost-volume layers at 480x640 (1/4 volume 48x120x160); weight {Cout, Cin, K, K} with
// d = K, or {Cin, Cout, K, K} for the transposed ones.
struct VolumeCase {
  const char* name;
  Shape input, weight;
  Conv3dParams params;
  bool transposed;
};

Shape volume(int64_t n, int64_t c, int64_t d, int64_t h, int64_t w) {
  Shape s{n, c, h, w};
  s.d = d;
  return s;
}

HostTensor random(Shape s, std::mt19937& rng) {
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  HostTensor t(s);
  for (float& v : t.data) v = u(rng);
  return t;
}

double medianNodeMs(Executor& exec, const std::map<std::string, HostTensor>& inputs, int reps) {
  std::vector<double> ms;
  for (int r = 0; r < reps; ++r) {
    exec.run(inputs);
    ms.push_back(exec.lastTimings().at(0).ms);
  }
  std::sort(ms.begin(), ms.end());
  return ms[ms.size() / 2];
}

// One row of the table: the graph's single node, timed.
void report(Context& ctx, const Graph& g, const CompileOptions& options, const char* name,
            const std::map<std::string, HostTensor>& inputs, int reps) {
  Executor exec(ctx, g, options);
  const double ms = medianNodeMs(exec, inputs, reps);
  const double gflop = exec.lastTimings().at(0).gflop;
  std::printf("%-44s %10.3f %10.3f %10.1f\n", name, gflop, ms, gflop / (ms * 1e-3));
}

// One row for a memory-bound node: `bytes` is what it reads and writes (NC4HW4, 16 per texel).
void reportBandwidth(Context& ctx, const Graph& g, const CompileOptions& options, const char* name,
                     const std::map<std::string, HostTensor>& inputs, double bytes, int reps) {
  Executor exec(ctx, g, options);
  const double ms = medianNodeMs(exec, inputs, reps);
  std::printf("%-44s %8.1f MB %10.3f %8.1f GB/s\n", name, bytes * 1e-6, ms, bytes / (ms * 1e-3) * 1e-9);
}

}  // namespace

int main(int argc, char** argv) {
  ContextOptions ctxOptions;
  CompileOptions options;
  options.profile = true;
  int reps = 5;
  std::string only;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--device" && i + 1 < argc)
      ctxOptions.device = argv[++i];
    else if (a == "--reps" && i + 1 < argc)
      reps = std::max(1, std::atoi(argv[++i]));
    else if (a == "--only" && i + 1 < argc)
      only = argv[++i];
    else if (a == "--shared" && i + 1 < argc)
      options.useSharedMemory = std::string(argv[++i]) == "on";
    else if (a == "--subgroup" && i + 1 < argc)
      options.subgroupGemm = std::string(argv[++i]) == "on";
    else {
      std::fprintf(stderr,
                   "usage: %s [--device N|NAME] [--reps N] [--shared on|off] [--subgroup on|off] [--only TEXT]\n",
                   argv[0]);
      return 2;
    }
  }
  try {
    Context ctx(ctxOptions);
    if (!ctx.device().timestamps) {
      std::fprintf(stderr, "device '%s' has no timestamp queries; cannot benchmark\n", ctx.device().name.c_str());
      return 1;
    }
    std::printf("device: %s, shared memory kernels: %s, subgroup GEMM allowed: %s, median of %d runs\n",
                ctx.device().name.c_str(),
                options.useSharedMemory.value_or(ctx.device().preferSharedMemory()) ? "on" : "off",
                options.subgroupGemm ? "yes" : "no", reps);
    std::mt19937 rng(1);

    {  // the fixed cost of one dispatch: a single-texel elementwise node
      Graph g;
      g.output("y", g.activation(g.input("x", {1, 4, 1, 1}), {Activation::ReLU}));
      Executor exec(ctx, g, options);
      std::printf("%-44s %10.3f ms\n", "empty dispatch (1 texel)",
                  medianNodeMs(exec, {{"x", random({1, 4, 1, 1}, rng)}}, reps));
    }

    const Case cases[] = {
        {"GEMM 1369x1152x384 (ViT-S qkv)", {1, 384, 1, 1369}, {1152, 384, 1, 1}, {}},
        {"GEMM 1369x1536x384 (ViT-S fc1)", {1, 384, 1, 1369}, {1536, 384, 1, 1}, {}},
        {"GEMM 1369x384x1536 (ViT-S fc2)", {1, 1536, 1, 1369}, {384, 1536, 1, 1}, {}},
    };
    std::printf("%-44s %10s %10s %10s\n", "kernel", "GFLOP", "ms", "GFLOPS");
    auto selected = [&](const char* name) { return std::string(name).find(only) != std::string::npos; };
    for (const Case& c : cases) {
      if (!selected(c.name)) continue;
      Graph g;
      auto x = g.input("x", c.input);
      auto w = g.constant("w", random(c.weight, rng));
      auto b = g.constant("b", random({1, c.weight.n, 1, 1}, rng));
      g.output("y", g.conv2d(x, w, b, c.params));
      report(ctx, g, options, c.name, {{"x", random(c.input, rng)}}, reps);
    }

    // IGEV's 3x3 convolutions, each on the exact implicit-GEMM path and on Winograd F(4x4, 3x3),
    // same run; GFLOPS are effective: 2 x the direct convolution's MACs / time.
    const Case convs[] = {
        {"conv3x3 128->128 @120x160", {1, 128, 120, 160}, {128, 128, 3, 3}, {.padH = 1, .padW = 1}},
        {"conv3x3 384->256 @120x160 (gru04 zr)", {1, 384, 120, 160}, {256, 384, 3, 3}, {.padH = 1, .padW = 1}},
        {"conv3x3 384->128 @120x160", {1, 384, 120, 160}, {128, 384, 3, 3}, {.padH = 1, .padW = 1}},
        {"conv3x3 256->128 @60x80", {1, 256, 60, 80}, {128, 256, 3, 3}, {.padH = 1, .padW = 1}},
        {"conv3x3 64->64 @480x640", {1, 64, 480, 640}, {64, 64, 3, 3}, {.padH = 1, .padW = 1}},
    };
    for (const Case& c : convs)
      for (bool winograd : {false, true}) {
        const std::string name = std::string(c.name) + (winograd ? " winograd" : " gemm");
        if (!selected(name.c_str())) continue;
        Graph g;
        auto x = g.input("x", c.input);
        auto w = g.constant("w", random(c.weight, rng));
        auto b = g.constant("b", random({1, c.weight.n, 1, 1}, rng));
        g.output("y", g.conv2d(x, w, b, c.params));
        CompileOptions o = options;
        o.winograd = winograd;
        report(ctx, g, o, name.c_str(), {{"x", random(c.input, rng)}}, reps);
      }

    const TransposedCase transposed[] = {
        {"convT k4s4 256->256 @37x49 (DAv2-L)", {1, 256, 37, 49}, {256, 256, 4, 4}, {.strideH = 4, .strideW = 4}},
        {"convT k2s2 512->512 @37x49 (DAv2-L)", {1, 512, 37, 49}, {512, 512, 2, 2}, {.strideH = 2, .strideW = 2}},
        {"convT k4s4 48->48 @37x49 (DAv2-S)", {1, 48, 37, 49}, {48, 48, 4, 4}, {.strideH = 4, .strideW = 4}},
        {"convT k4s2p1 160->96 @15x20 (IGEV)",
         {1, 160, 15, 20},
         {160, 96, 4, 4},
         {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}},
        {"convT k4s2p1 64->9 @240x320 (IGEV)",
         {1, 64, 240, 320},
         {64, 9, 4, 4},
         {.strideH = 2, .strideW = 2, .padH = 1, .padW = 1}},
    };
    for (const TransposedCase& c : transposed) {
      if (!selected(c.name)) continue;
      Graph g;
      auto x = g.input("x", c.input);
      auto w = g.constant("w", random(c.weight, rng));
      auto b = g.constant("b", random({1, c.weight.c, 1, 1}, rng));
      g.output("y", g.convTranspose2d(x, w, b, c.params));
      report(ctx, g, options, c.name, {{"x", random(c.input, rng)}}, reps);
    }

    const VolumeCase volumes[] = {
        {"conv3d k3 8->8 @48x120x160 (corr_stem)", volume(1, 8, 48, 120, 160), volume(8, 8, 3, 3, 3), {1, 1}, false},
        {"conv3d k3s2 8->16 from 48x120x160 (conv1.0)",
         volume(1, 8, 48, 120, 160),
         volume(16, 8, 3, 3, 3),
         {2, 1},
         false},
        {"conv3d k3 16->16 @24x60x80 (conv1.1)", volume(1, 16, 24, 60, 80), volume(16, 16, 3, 3, 3), {1, 1}, false},
        {"conv3d k3 32->32 @12x30x40 (agg_0.1)", volume(1, 32, 12, 30, 40), volume(32, 32, 3, 3, 3), {1, 1}, false},
        {"convT3d k4s2p1 48->32 @6x15x20 (conv3_up)", volume(1, 48, 6, 15, 20), volume(48, 32, 4, 4, 4), {2, 1}, true},
        {"convT3d k4s2p1 16->8 @24x60x80 (conv1_up)", volume(1, 16, 24, 60, 80), volume(16, 8, 4, 4, 4), {2, 1}, true},
    };
    for (const VolumeCase& c : volumes) {
      if (!selected(c.name)) continue;
      Graph g;
      auto x = g.input("x", c.input);
      auto w = g.constant("w", random(c.weight, rng));
      const int64_t cout = c.transposed ? c.weight.c : c.weight.n;
      auto b = g.constant("b", random({1, cout, 1, 1}, rng));
      const ActivationSpec leaky{Activation::LeakyReLU, 0.01f};
      g.output("y", c.transposed ? g.convTranspose3d(x, w, b, c.params, leaky) : g.conv3d(x, w, b, c.params, leaky));
      report(ctx, g, options, c.name, {{"x", random(c.input, rng)}}, reps);
    }

    // IGEV's instance norms: one workgroup per 4-channel plane, so few workgroups for few channels.
    const std::pair<const char*, Shape> instanceNorms[] = {
        {"instance norm 48 @120x160 (IGEV)", {1, 48, 120, 160}},
        {"instance norm 96 @120x160 (IGEV)", {1, 96, 120, 160}},
        {"instance norm 32 @240x320 (IGEV)", {1, 32, 240, 320}},
    };
    for (const auto& [name, shape] : instanceNorms) {
      if (!selected(name)) continue;
      Graph g;
      g.output("y", g.instanceNorm(g.input("x", shape), 1e-5f, {Activation::LeakyReLU, 0.01f}));
      report(ctx, g, options, name, {{"x", random(shape, rng)}}, reps);
    }

    // IGEV's update loop at 480x640: the GRU update of a 1/4 hidden state (reads h, z, q, writes
    // h), pool2x of it, and the final upsampling (reads 9 logits, writes 1 channel).
    const double texel = 16.0, quarter = 120.0 * 160.0, full = 480.0 * 640.0;
    if (selected("gruUpdate 128 @120x160")) {
      Graph g;
      auto h = g.input("h", {1, 128, 120, 160}), zr = g.input("zr", {1, 256, 120, 160}),
           q = g.input("q", {1, 128, 120, 160});
      g.output("y", g.gruUpdate(h, zr, q));
      reportBandwidth(ctx, g, options, "gruUpdate 128 @120x160",
                      {{"h", random({1, 128, 120, 160}, rng)},
                       {"zr", random({1, 256, 120, 160}, rng)},
                       {"q", random({1, 128, 120, 160}, rng)}},
                      4 * 32 * quarter * texel, reps);
    }
    if (selected("avg_pool2d 3/2/1 128 @120x160")) {
      Graph g;
      g.output("y", g.avgPool2d(g.input("x", {1, 128, 120, 160}), 3, 2, 1));
      reportBandwidth(ctx, g, options, "avg_pool2d 3/2/1 128 @120x160", {{"x", random({1, 128, 120, 160}, rng)}},
                      (32 * quarter + 32 * quarter / 4) * texel, reps);
    }
    if (selected("contextUpsample 120x160->480x640")) {
      Graph g;
      g.output("y", g.contextUpsample(g.input("disp", {1, 1, 120, 160}), g.input("logits", {1, 9, 480, 640}), 4.0f));
      reportBandwidth(ctx, g, options, "contextUpsample 120x160->480x640",
                      {{"disp", random({1, 1, 120, 160}, rng)}, {"logits", random({1, 9, 480, 640}, rng)}},
                      (quarter + 3 * full + full) * texel, reps);
    }

    // IGEV's stereo ops at 480x640 (1/4 resolution 120x160): the all-pairs correlation (once per
    // frame), the geometry lookup (32 times per frame), the gwc volume and the initial disparity.
    const Shape features{1, 96, 120, 160};
    Shape geoShape{1, 8, 120, 160}, logitsShape{1, 1, 120, 160};
    geoShape.d = logitsShape.d = 48;
    if (selected("all-pairs corr 96 ch @120x160")) {
      Graph g;
      g.output("c", g.allPairsCorrelation(g.input("l", features), g.input("r", features)));
      report(ctx, g, options, "all-pairs corr 96 ch @120x160",
             {{"l", random(features, rng)}, {"r", random(features, rng)}}, reps);
    }
    if (selected("geometry lookup 8x48, L2 r4 @120x160")) {
      Graph g;
      const Shape corr{1, 160, 120, 160}, disp{1, 1, 120, 160};
      g.output("f", g.geometryLookup(g.input("geo", geoShape), g.input("corr", corr), g.input("disp", disp), 2, 4));
      HostTensor d = random(disp, rng);
      for (float& v : d.data) v = (v + 1.0f) * 24.0f;  // 0..48, inside the volume as IGEV's are
      report(ctx, g, options, "geometry lookup 8x48, L2 r4 @120x160",
             {{"geo", random(geoShape, rng)}, {"corr", random(corr, rng)}, {"disp", d}}, reps);
    }
    if (selected("gwc volume 96 ch, 8 groups, D48 @120x160")) {
      Graph g;
      g.output("v", g.gwcVolume(g.input("l", features), g.input("r", features), 8, 48));
      report(ctx, g, options, "gwc volume 96 ch, 8 groups, D48 @120x160",
             {{"l", random(features, rng)}, {"r", random(features, rng)}}, reps);
    }
    if (selected("disparity regression D48 @120x160")) {
      Graph g;
      g.output("d", g.disparityRegression(g.input("logits", logitsShape)));
      report(ctx, g, options, "disparity regression D48 @120x160", {{"logits", random(logitsShape, rng)}}, reps);
    }

    // CogStereo's LU-KSS at 1/4 of 480x640: the anchor graph once per frame (theta 0.2, K 8),
    // then fit + apply in each of the 32 iterations.
    if (selected("LU-KSS K8 @120x160")) {
      const Shape map{1, 1, 120, 160};
      Graph g;
      const LukssParams p;
      auto x = g.input("dnew", map);
      auto graph = g.lukssAnchors(g.input("u", map), p, "anchors");
      g.output("y", g.lukssApply(x, g.lukssFit(x, g.input("dprev", map), graph, p, "fit"), "apply"));
      Executor exec(ctx, g, options);
      const std::map<std::string, HostTensor> inputs = {
          {"u", random(map, rng)}, {"dnew", random(map, rng)}, {"dprev", random(map, rng)}};
      std::vector<double> anchors, iteration;
      for (int r = 0; r < reps; ++r) {
        exec.run(inputs);
        std::map<std::string, double> ms;
        for (const NodeTiming& t : exec.lastTimings()) ms[t.node] = t.ms;
        anchors.push_back(ms.at("anchors"));
        iteration.push_back(ms.at("fit") + ms.at("apply"));
      }
      std::sort(anchors.begin(), anchors.end());
      std::sort(iteration.begin(), iteration.end());
      std::printf("%-44s %10.3f ms once, %8.3f ms per iteration (fit + apply)\n", "LU-KSS K8 @120x160",
                  anchors[anchors.size() / 2], iteration[iteration.size() / 2]);
    }

    const AttentionCase attentionCases[] = {
        {"attention DAv2-S 1814 tok, 6x64", 1814, 1814, {.heads = 6, .dim = 384, .kOffset = 384, .vOffset = 768}, true},
        {"attention UG-SCA 19200x1813, 1x128", 19200, 1813, {.heads = 1, .dim = 128}, false},
    };
    for (const AttentionCase& c : attentionCases) {
      if (!selected(c.name)) continue;
      Graph g;
      std::map<std::string, HostTensor> inputs;
      if (c.fusedQkv) {
        auto qkv = g.input("qkv", {1, 3 * c.params.dim, 1, c.queries});
        g.output("y", g.attention(qkv, qkv, qkv, c.params));
        inputs["qkv"] = random({1, 3 * c.params.dim, 1, c.queries}, rng);
      } else {
        auto q = g.input("q", {1, c.params.dim, 1, c.queries});
        auto k = g.input("k", {1, c.params.dim, 1, c.keys});
        auto v = g.input("v", {1, c.params.dim, 1, c.keys});
        g.output("y", g.attention(q, k, v, c.params));
        inputs["q"] = random({1, c.params.dim, 1, c.queries}, rng);
        inputs["k"] = random({1, c.params.dim, 1, c.keys}, rng);
        inputs["v"] = random({1, c.params.dim, 1, c.keys}, rng);
      }
      report(ctx, g, options, c.name, inputs, reps);
    }
  } catch (const Error& e) {
    std::fprintf(stderr, "cogstereo-bench-kernels: %s\n", e.what());
    return 1;
  }
  return 0;
}
