#pragma once
// A whole network on one device: compile time with cold and warm caches, latency over repeated
// runs after a warm-up, back-to-back throughput, the device memory it holds, and every node's
// GPU time, work and bytes from a profiled run (timestamps around each node).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "bench/network.hpp"
#include "bench/peaks.hpp"
#include "bench/stats.hpp"
#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"

namespace cogstereo::bench {

struct ModelBenchOptions {
  // One of builtinModels(); with a weights file, the file's family decides and this is ignored.
  std::string model = "igev";
  std::string weights;  // empty: seeded weights of the model (speed does not depend on values)
  NetworkShape shape;
  int warmup = 1, reps = 5;
  bool peaks = false;  // also measure the device's peaks (the roofline's roofs), same device, same run
  ContextOptions context;
  CompileOptions compile;
};

struct ModelBenchResult {
  std::string model, family, device, driver;
  double compileColdMs = 0, compileWarmMs = 0;
  // Each compile by stage: reading the weights file and building the graph, then the
  // executor's own stages (Executor::compileStages).
  std::vector<CompileStage> compileColdStages, compileWarmStages;
  WarmupReport coldWarmup, warmWarmup;                       // what the warm-up and its helpers did in each
  std::vector<PipelineTiming> coldPipelines, warmPipelines;  // each pipeline's cost in each
  size_t pipelines = 0;           // distinct pipelines the network compiles (lavapipe JITs each at its first dispatch)
  SubmissionLayout submission;    // how each frame is submitted
  bool fp16Arithmetic = false;    // the GEMM convolutions ran their fp16 twins (CompileOptions::fp16Arithmetic)
  std::vector<double> latencyMs;  // each timed run, in order
  Summary latency;
  double runsPerSecond = 0;  // the timed runs back to back
  uint64_t activationBytes = 0, unaliasedActivationBytes = 0, weightBytes = 0;
  std::vector<NodeTiming> nodes;  // one profiled run; empty on a device without timestamps
  std::optional<Peaks> peaks;     // with ModelBenchOptions::peaks
};

// Same-run A/B: two builds of the network on one device that differ in one CompileOptions switch
// (winograd, shared or subgroup: A on, B off; fp16: A fp16, B fp32), run alternately, A then B,
// so that the machine's drift reaches both alike. The ratio is taken pair by pair.
struct AbResult {
  std::string model, device, driver, switchName;
  std::vector<double> aMs, bMs;  // each timed run, in order
  Summary a, b, ratio;           // ratio: B / A of each pair
};
AbResult benchModelAb(const ModelBenchOptions& options, const std::string& switchName);

// Cold: a fresh pipeline cache (and, on Mesa drivers, a fresh MESA_SHADER_CACHE_DIR) for the
// first compile; warm: a second compile on the caches the first filled. Throws cogstereo::Error.
ModelBenchResult benchModel(const ModelBenchOptions& options);

}  // namespace cogstereo::bench
