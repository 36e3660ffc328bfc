// A stereo network on the device: whole-model time (after one warm-up run), time per stage, the
// slowest nodes and the device memory it holds, with seeded weights (speed does not depend on
// the values): IGEV-Stereo's sceneflow configuration, or CogStereo of a DAv2 size.
//   cogstereo-bench-stereo [--model igev|cogstereo-vits|cogstereo-vitb|cogstereo-vitl] [--height 480 --width 640]
//                          [--iters 32] [--reps 1] [--top 5] [--device N|NAME]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <string>

#include "cogstereo/cogstereo.hpp"

using namespace cogstereo;

namespace {

// The stage a node belongs to, from the name the builder gave it (runtime/models/igev_graph.cpp).
std::string stageOf(const std::string& node) {
  auto starts = [&](const char* p) { return node.rfind(p, 0) == 0; };
  if (starts("dav2.")) return "CogStereo: DAv2 features (left)";
  if (starts("adapter.")) return "CogStereo: uncertainty adapter";
  if (starts("ugsca.")) return "CogStereo: UG-SCA";
  if (starts("lukss.")) return "CogStereo: LU-KSS anchor graph";
  if (starts("uncertainty_")) return "CogStereo: uncertainty upsample";
  if (starts("left.feature") || starts("right.feature")) return "feature (MobileNetV2 + neck, L+R)";
  if (starts("left.stem") || starts("right.stem")) return "stem_2 + stem_4 (L+R)";
  if (starts("left.") || starts("right.")) return "match conv + desc (L+R)";
  if (starts("gwc_volume") || starts("corr_stem") || starts("corr_feature_att")) return "gwc volume + corr_stem + att";
  if (starts("cost_agg")) return "cost_agg hourglass (3-D)";
  if (starts("classifier") || starts("init_disp")) return "classifier + disparity regression";
  if (starts("cnet")) return "cnet context encoder";
  if (starts("context_zqr")) return "context_zqr_convs";
  if (starts("all_pairs_corr")) return "all-pairs correlation";
  if (starts("iter")) {
    const std::string rest = node.substr(node.find('.') + 1);
    if (rest.rfind("geo_feat", 0) == 0) return "update: geometry lookup";
    if (rest.rfind("lukss", 0) == 0) return "update: LU-KSS";
    if (rest.rfind("gru", 0) == 0) return "update: " + rest.substr(0, 5);
    if (rest.rfind("encoder", 0) == 0) return "update: motion encoder";
    if (rest.rfind("disp", 0) == 0) return "update: disp head";
    if (rest.rfind("mask", 0) == 0) return "update: mask_feat_4 (last)";
    return "update: pool / interp";
  }
  return "final upsample";
}

// The network under test: an IGEV or a CogStereo model, with seeded weights written for it.
class Network {
 public:
  Network(Context& ctx, const std::string& model, int height, int width, int iters, const CompileOptions& options) {
    weights_ = (std::filesystem::temp_directory_path() / ("cogstereo_bench_" + model + ".safetensors")).string();
    if (model == "igev") {
      const IgevConfig cfg = IgevConfig::builtin("igev");
      writeSeededWeights(weights_, 1, cfg.expectedWeights(),
                         {{"family", "igev"}, {"model", "igev"}, {"config", cfg.toJson()}});
      igev_ = std::make_unique<IgevStereo>(ctx, weights_, height, width, iters, options);
    } else {
      const CogStereoConfig cfg = CogStereoConfig::builtin(model);
      writeSeededWeights(weights_, 1, cfg.expectedWeights(),
                         {{"family", "cogstereo"}, {"model", cfg.name}, {"config", cfg.toJson()}});
      cog_ = std::make_unique<CogStereo>(ctx, weights_, height, width, iters, 518, options);
    }
  }
  ~Network() { std::filesystem::remove(weights_); }
  void run(const Image8& left, const Image8& right) {
    if (igev_)
      igev_->run(left, right);
    else
      cog_->run(left, right);
  }
  Executor& executor() { return igev_ ? igev_->executor() : cog_->executor(); }

 private:
  std::string weights_;
  std::unique_ptr<IgevStereo> igev_;
  std::unique_ptr<CogStereo> cog_;
};

}  // namespace

int main(int argc, char** argv) {
  int height = 480, width = 640, iters = 32, reps = 1, topNodes = 5;
  std::string model = "igev";
  ContextOptions ctxOptions;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string a = argv[i], v = argv[i + 1];
    if (a == "--model")
      model = v;
    else if (a == "--height")
      height = std::stoi(v);
    else if (a == "--width")
      width = std::stoi(v);
    else if (a == "--iters")
      iters = std::stoi(v);
    else if (a == "--reps")
      reps = std::max(1, std::stoi(v));
    else if (a == "--top")
      topNodes = std::max(0, std::stoi(v));
    else if (a == "--device")
      ctxOptions.device = v;
    else {
      std::fprintf(stderr, "unknown option %s\n", a.c_str());
      return 2;
    }
  }
  try {
    Context ctx(ctxOptions);
    CompileOptions options;
    options.profile = true;
    const auto c0 = std::chrono::steady_clock::now();
    Network net(ctx, model, height, width, iters, options);
    const double compileMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - c0).count();
    Image8 left{height, width, std::vector<unsigned char>(static_cast<size_t>(height) * width * 3)}, right = left;
    for (size_t i = 0; i < left.bgr.size(); ++i) {
      left.bgr[i] = static_cast<unsigned char>((i * 2654435761u) >> 24);
      right.bgr[i] = static_cast<unsigned char>(((i + 7) * 2654435761u) >> 24);
    }

    net.run(left, right);  // warm-up, as bench/stereo_pytorch.py does: first-touch of the arenas
    std::vector<double> wall;
    std::map<std::string, double> nodeMs, stageMs;  // averaged over runs
    double gflop = 0;
    for (int r = 0; r < reps; ++r) {
      const auto t0 = std::chrono::steady_clock::now();
      net.run(left, right);
      wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      gflop = 0;
      for (const auto& t : net.executor().lastTimings()) {
        nodeMs[t.node + " (" + t.op + ")"] += t.ms / reps;
        stageMs[stageOf(t.node)] += t.ms / reps;
        gflop += t.gflop;
      }
    }
    std::sort(wall.begin(), wall.end());
    const MemoryPlan& plan = net.executor().memoryPlan();
    std::printf("%s %dx%d, %d iterations, on %s: median %.3f s over %d runs (%.1f GFLOP), compile %.0f ms\n",
                model.c_str(), width, height, iters, ctx.device().name.c_str(), wall[wall.size() / 2], reps, gflop,
                compileMs);
    std::printf("device memory: activations %.1f MiB (%.1f MiB unaliased) + weights %.1f MiB\n",
                plan.totalBytes() / 1048576.0, plan.unaliasedBytes() / 1048576.0,
                net.executor().weightBytes() / 1048576.0);
    std::printf("by stage:\n");
    for (const auto& [stage, ms] : stageMs) std::printf("  %9.1f ms  %s\n", ms, stage.c_str());
    std::vector<std::pair<double, std::string>> top;
    for (const auto& [name, ms] : nodeMs) top.emplace_back(ms, name);
    std::sort(top.rbegin(), top.rend());
    std::printf("%d slowest nodes:\n", topNodes);
    for (size_t i = 0; i < std::min<size_t>(topNodes, top.size()); ++i)
      std::printf("  %9.1f ms  %s\n", top[i].first, top[i].second.c_str());
  } catch (const Error& e) {
    std::fprintf(stderr, "cogstereo-bench-stereo: %s\n", e.what());
    return 1;
  }
  return 0;
}
