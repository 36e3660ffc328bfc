#include "bench/model_bench.hpp"

#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <optional>

#include "cogstereo/cogstereo_net.hpp"
#include "cogstereo/dav2.hpp"
#include "cogstereo/error.hpp"
#include "cogstereo/igev.hpp"
#include "cogstereo/weights.hpp"
#include "vk/device_info.hpp"

namespace cogstereo::bench {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// A directory that is removed with this.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("cogstereo_bench_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

std::string familyOf(const std::string& model) { return model.substr(0, model.find('-')); }

// Seeded weights for a built-in configuration, written to `path`.
void writeSeeded(const std::string& model, const std::string& path) {
  const std::string family = familyOf(model);
  if (family == "dav2") {
    const Dav2Config cfg = Dav2Config::builtin(model);
    writeSeededWeights(path, 1, cfg.expectedWeights(),
                       {{"family", "dav2"}, {"model", model}, {"config", cfg.toJson()}});
  } else if (family == "igev") {
    const IgevConfig cfg = IgevConfig::builtin(model);
    writeSeededWeights(path, 1, cfg.expectedWeights(),
                       {{"family", "igev"}, {"model", model}, {"config", cfg.toJson()}});
  } else if (family == "cogstereo") {
    const CogStereoConfig cfg = CogStereoConfig::builtin(model);
    writeSeededWeights(path, 1, cfg.expectedWeights(),
                       {{"family", "cogstereo"}, {"model", cfg.name}, {"config", cfg.toJson()}});
  } else {
    throw Error(ErrorKind::InvalidArgument, "model '" + model +
                                                "' is not one of dav2-vits, dav2-vitb, dav2-vitl, igev, "
                                                "cogstereo-vits, cogstereo-vitb, cogstereo-vitl");
  }
}

Image8 pattern(int64_t h, int64_t w, uint32_t salt) {
  Image8 img{static_cast<int>(h), static_cast<int>(w), std::vector<unsigned char>(static_cast<size_t>(h * w * 3))};
  for (size_t i = 0; i < img.bgr.size(); ++i) img.bgr[i] = static_cast<unsigned char>(((i + salt) * 2654435761u) >> 24);
  return img;
}

// One of the three networks, built through its public class as an application would.
class Network {
 public:
  Network(Context& ctx, const std::string& family, const ModelBenchOptions& o, const std::string& weights,
          const CompileOptions& compile)
      : left_(pattern(o.height, o.width, 0)), right_(pattern(o.height, o.width, 7)) {
    if (family == "dav2")
      dav2_ = std::make_unique<DepthAnythingV2>(ctx, weights, o.height, o.width, o.inputSize, compile);
    else if (family == "igev")
      igev_ = std::make_unique<IgevStereo>(ctx, weights, o.height, o.width, o.iterations, compile);
    else
      cog_ = std::make_unique<CogStereo>(ctx, weights, o.height, o.width, o.iterations, o.inputSize, compile);
  }
  void run() {
    if (dav2_)
      dav2_->run(left_);
    else if (igev_)
      igev_->run(left_, right_);
    else
      cog_->run(left_, right_);
  }
  Executor& executor() { return dav2_ ? dav2_->executor() : igev_ ? igev_->executor() : cog_->executor(); }

 private:
  Image8 left_, right_;
  std::unique_ptr<DepthAnythingV2> dav2_;
  std::unique_ptr<IgevStereo> igev_;
  std::unique_ptr<CogStereo> cog_;
};

// Points MESA_SHADER_CACHE_DIR at `dir` while alive (Mesa reads it when a device is created),
// then restores what was there.
class MesaCacheDir {
 public:
  explicit MesaCacheDir(const fs::path& dir) {
    if (const char* v = std::getenv("MESA_SHADER_CACHE_DIR")) before_ = v;
    ::setenv("MESA_SHADER_CACHE_DIR", dir.c_str(), 1);
  }
  ~MesaCacheDir() {
    if (before_)
      ::setenv("MESA_SHADER_CACHE_DIR", before_->c_str(), 1);
    else
      ::unsetenv("MESA_SHADER_CACHE_DIR");
  }
  MesaCacheDir(const MesaCacheDir&) = delete;
  MesaCacheDir& operator=(const MesaCacheDir&) = delete;

 private:
  std::optional<std::string> before_;
};

// The weights a run uses: the given file, or seeded ones written into `scratch`.
struct RunWeights {
  std::string path, family, model;
};
RunWeights runWeights(const ModelBenchOptions& o, const TempDir& scratch) {
  if (o.reps < 1 || o.warmup < 0)
    throw Error(ErrorKind::InvalidArgument, "reps must be at least 1 and warm-up runs at least 0");
  RunWeights w{o.weights, "", o.model};
  if (w.path.empty()) {
    w.path = (scratch.path / (o.model + ".safetensors")).string();
    writeSeeded(o.model, w.path);
  }
  const WeightStore store(w.path);
  w.family = store.metadataValue("family");
  if (store.metadata().count("model")) w.model = store.metadataValue("model");
  return w;
}

}  // namespace

AbResult benchModelAb(const ModelBenchOptions& o, const std::string& switchName) {
  TempDir scratch("ab");
  const RunWeights w = runWeights(o, scratch);
  CompileOptions a = o.compile, b = o.compile;
  a.profile = b.profile = false;
  if (switchName == "winograd") {
    a.winograd = true;
    b.winograd = false;
  } else if (switchName == "shared") {
    a.useSharedMemory = true;
    b.useSharedMemory = false;
  } else if (switchName == "subgroup") {
    a.subgroupGemm = true;
    b.subgroupGemm = false;
  } else {
    throw Error(ErrorKind::InvalidArgument, "A/B switch '" + switchName + "' is not one of winograd, shared, subgroup");
  }
  Context ctx(o.context);
  AbResult r{w.model, ctx.device().name, vk::driverDescription(ctx.device()), switchName, {}, {}, {}, {}, {}};
  Network netA(ctx, w.family, o, w.path, a), netB(ctx, w.family, o, w.path, b);
  for (int i = 0; i < o.warmup; ++i) {
    netA.run();
    netB.run();
  }
  std::vector<double> ratios;
  for (int i = 0; i < o.reps; ++i) {
    auto t = Clock::now();
    netA.run();
    r.aMs.push_back(msSince(t));
    t = Clock::now();
    netB.run();
    r.bMs.push_back(msSince(t));
    ratios.push_back(r.bMs.back() / r.aMs.back());
  }
  r.a = summarize(r.aMs);
  r.b = summarize(r.bMs);
  r.ratio = summarize(ratios);
  return r;
}

ModelBenchResult benchModel(const ModelBenchOptions& o) {
  TempDir scratch("model");
  const RunWeights w = runWeights(o, scratch);
  const std::string& weights = w.path;
  const std::string& family = w.family;
  ModelBenchResult r;
  r.model = w.model;

  // Both caches empty for the cold compile, then filled for the warm one.
  const fs::path pipelineCache = scratch.path / "pipeline-cache", mesaCache = scratch.path / "mesa-cache";
  fs::create_directories(pipelineCache);
  fs::create_directories(mesaCache);
  const MesaCacheDir mesa(mesaCache);
  ContextOptions contextOptions = o.context;
  contextOptions.pipelineCacheDir = pipelineCache.string();
  CompileOptions plain = o.compile;
  plain.profile = false;
  {
    Context cold(contextOptions);
    const auto t0 = Clock::now();
    Network net(cold, family, o, weights, plain);
    r.compileColdMs = msSince(t0);
  }  // writes the pipeline cache
  Context ctx(contextOptions);
  r.device = ctx.device().name;
  r.driver = vk::driverDescription(ctx.device());
  const auto t0 = Clock::now();
  Network net(ctx, family, o, weights, plain);
  r.compileWarmMs = msSince(t0);

  for (int i = 0; i < o.warmup; ++i) net.run();
  const auto loop = Clock::now();
  for (int i = 0; i < o.reps; ++i) {
    const auto t = Clock::now();
    net.run();
    r.latencyMs.push_back(msSince(t));
  }
  r.runsPerSecond = o.reps / (msSince(loop) * 1e-3);
  r.latency = summarize(r.latencyMs);
  const MemoryPlan& plan = net.executor().memoryPlan();
  r.activationBytes = plan.totalBytes();
  r.unaliasedActivationBytes = plan.unaliasedBytes();
  r.weightBytes = net.executor().weightBytes();

  // Per-node times from a profiled build of the same network: the timestamps are kept out of
  // the latency runs above.
  CompileOptions profiled = o.compile;
  profiled.profile = true;
  Network timed(ctx, family, o, weights, profiled);
  timed.run();
  timed.run();
  r.nodes = timed.executor().lastTimings();  // empty on a device without timestamp queries
  if (o.peaks) r.peaks = measurePeaks(ctx, o.reps);
  return r;
}

}  // namespace cogstereo::bench
