#include "bench/model_bench.hpp"

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <optional>

#include "cogstereo/error.hpp"
#include "vk/device_info.hpp"
#include "vk/mesa_cache.hpp"

namespace cogstereo::bench {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// A network's compile by stage: what its constructor spent outside the executor (the weights
// file, the graph), then the executor's stages.
std::vector<CompileStage> stagesOf(Executor& executor, double totalMs) {
  std::vector<CompileStage> stages{{"weights file, graph", totalMs}};
  for (const CompileStage& stage : executor.compileStages()) {
    stages.front().ms -= stage.ms;
    stages.push_back(stage);
  }
  return stages;
}

void checkCounts(const ModelBenchOptions& o) {
  if (o.reps < 1 || o.warmup < 0)
    throw Error(ErrorKind::InvalidArgument, "reps must be at least 1 and warm-up runs at least 0");
}

}  // namespace

AbResult benchModelAb(const ModelBenchOptions& o, const std::string& switchName) {
  checkCounts(o);
  TempDir scratch("ab");
  const RunWeights w = runWeights(o.model, o.weights, scratch);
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
  } else if (switchName == "fp16") {
    a.precision = Precision::FP16;
    b.precision = Precision::FP32;
  } else if (switchName == "fp16-arithmetic") {
    a.precision = b.precision = Precision::FP16;
    a.fp16Arithmetic = true;
    b.fp16Arithmetic = false;
  } else {
    throw Error(ErrorKind::InvalidArgument,
                "A/B switch '" + switchName + "' is not one of winograd, shared, subgroup, fp16, fp16-arithmetic");
  }
  Context ctx(o.context);
  AbResult r{w.model, ctx.device().name, vk::driverDescription(ctx.device()), switchName, {}, {}, {}, {}, {}};
  Network netA(ctx, w, o.shape, a), netB(ctx, w, o.shape, b);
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
  checkCounts(o);
  TempDir scratch("model");
  const RunWeights w = runWeights(o.model, o.weights, scratch);
  ModelBenchResult r;
  r.model = w.model;
  r.family = w.family;

  // Both caches empty for the cold compile, then filled for the warm one.
  const fs::path pipelineCache = scratch.path / "pipeline-cache", mesaCache = scratch.path / "mesa-cache";
  fs::create_directories(pipelineCache);
  fs::create_directories(mesaCache);
  const vk::ScopedMesaCacheDir mesa(mesaCache);
  ContextOptions contextOptions = o.context;
  contextOptions.pipelineCacheDir = pipelineCache.string();
  CompileOptions plain = o.compile;
  plain.profile = false;
  {
    Context cold(contextOptions);
    const auto t0 = Clock::now();
    Network net(cold, w, o.shape, plain);
    r.compileColdMs = msSince(t0);
    r.compileColdStages = stagesOf(net.executor(), r.compileColdMs);
    r.coldWarmup = net.executor().warmup();
    r.coldPipelines = net.executor().pipelineTimings();
  }  // writes the pipeline cache
  Context ctx(contextOptions);
  r.device = ctx.device().name;
  r.driver = vk::driverDescription(ctx.device());
  const auto t0 = Clock::now();
  Network net(ctx, w, o.shape, plain);
  r.compileWarmMs = msSince(t0);
  r.compileWarmStages = stagesOf(net.executor(), r.compileWarmMs);
  r.warmWarmup = net.executor().warmup();
  r.warmPipelines = net.executor().pipelineTimings();
  r.pipelines = net.executor().pipelineCount();
  r.submission = net.executor().submission();
  r.fp16Arithmetic = net.executor().fp16Arithmetic();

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
  Network timed(ctx, w, o.shape, profiled);
  timed.run();
  timed.run();
  r.nodes = timed.executor().lastTimings();  // empty on a device without timestamp queries
  if (o.peaks) r.peaks = measurePeaks(ctx, o.reps);
  return r;
}

}  // namespace cogstereo::bench
