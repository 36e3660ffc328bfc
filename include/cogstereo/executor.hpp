#pragma once
// The Executor compiles a Graph for one Context: it plans memory, uploads constants, creates
// every pipeline and descriptor set, warms each pipeline up and records the frame's command
// buffers.
// run() then only copies inputs in, submits (once per frame where the device has timeline
// semaphores, else once per graph mark) and copies outputs out.
// The Context must outlive its Executors. One Executor is used by one thread at a time;
// Executors of one Context may run on different threads (the queue is locked).
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cogstereo/context.hpp"
#include "cogstereo/graph.hpp"
#include "cogstereo/tensor.hpp"

namespace cogstereo {

// How kernels read tensors. Auto: through uniform texel buffers (on lavapipe a texelFetch is a
// branch-free gather, a storage-buffer load at a computed address a loop over the SIMD lanes),
// and through storage buffers in a dispatch where a binding exceeds maxTexelBufferElements (65536
// on SwiftShader and many mobile GPUs). Forcing one path is for tests and benchmarks.
enum class TensorReads { Auto, TexelBuffers, StorageBuffers };

// A class of GPU whose limits (and type) the planners assume over the real device's, so that a
// CPU driver takes the GPU branches (runtime/vk/device_profile.hpp). None: the device as it is.
enum class DeviceProfile { None, Desktop, Mobile };

// How tensors are stored between kernels. FP16: weights and activations as fp16 texels (half
// the device memory and traffic); the graph's inputs and outputs, tensors pinned by
// Graph::keepFp32 and bindings that hold indices, coordinates or disparities keep fp32
// (runtime/graph/precision_plan.hpp). Arithmetic stays fp32 inside each kernel except where
// CompileOptions::fp16Arithmetic puts the GEMM convolutions on fp16.
enum class Precision { FP32, FP16 };
const char* precisionName(Precision p);  // "fp32", "fp16"

struct CompileOptions {
  bool profile = false;  // timestamp queries around every node
  // One dispatch per pipeline during the compile, for drivers that compile a pipeline's code at
  // its first dispatch (lavapipe's LLVM JIT), so that the first run does not; unset: on those
  // drivers only (vk::compilesAtFirstDispatch), the others compile at pipeline creation.
  std::optional<bool> warmup;
  // Helper devices that compile pipelines beside the graph's device during the warm-up
  // (runtime/graph/compile_ahead.hpp); unset: one fewer than the host has threads on drivers
  // that compile at first dispatch (lavapipe) with Mesa's shader cache on, else none; 0: none.
  std::optional<unsigned> warmupHelpers;
  // Force the shared-memory kernels on or off; unset: DeviceInfo::preferSharedMemory().
  std::optional<bool> useSharedMemory;
  // Let wide pointwise layers run gemm_subgroup.comp where it can (a CPU device with 8-lane
  // subgroups, no shared memory); false keeps them on conv_gemm. Same bits either way: for
  // benchmarks and driver tests.
  bool subgroupGemm = true;
  // Largest block the activation memory plan, and the weights' segments, may use (a weight larger
  // than that gets a block of its own); 0: maxMemoryAllocationSize for activations, 256 MiB for
  // weight segments.
  uint64_t maxArenaBytes = 0;
  // Fill all activation memory with NaN before every run, so that a kernel which skips an
  // element, or reads one before it is written, cannot go unnoticed (tests, conformance).
  bool poisonMemory = false;
  // Force 3x3 stride-1 pad-1 convolutions onto the Winograd F(4x4, 3x3) path or off it; unset:
  // the rule in conv2d_winograd.cpp. Winograd results are close to, not bit-equal with, the
  // direct sum.
  std::optional<bool> winograd;
  TensorReads tensorReads = TensorReads::Auto;
  // Unset: COGSTEREO_DEVICE_PROFILE (desktop, mobile or none) from the environment.
  std::optional<DeviceProfile> deviceProfile;
  // The most estimated GPU time one command buffer may hold, so that none trips a watchdog;
  // unset: 100 ms on GPUs, unbounded on CPU drivers (runtime/graph/command_buffer_plan.hpp).
  std::optional<double> commandBufferBudgetMs;
  Precision precision = Precision::FP32;
  // Under Precision::FP16, the GEMM kernels (2-D, 3-D and transposed convolutions, linear
  // layers) multiply and sum in fp16 registers (their twins conv_gemm_f16.comp, conv3d_gemm_f16,
  // conv_transpose_gemm_f16, conv_transpose3d_gemm_f16), their bias, residual and activation in
  // fp32: half the registers and, on GPUs with packed fp16 ALUs, twice the rate. Unset: on GPUs (and under a
  // device profile) that enable shaderFloat16; CPU drivers have no fp16 ALUs (lavapipe runs it
  // at a quarter of its fp32 rate). true where the device lacks shaderFloat16, or under
  // Precision::FP32, is an error.
  std::optional<bool> fp16Arithmetic;
};

// How run() submits a frame (runtime/graph/recording.hpp).
struct SubmissionLayout {
  size_t commandBuffers = 0;
  size_t submits = 0;  // vkQueueSubmit calls per frame
  // Progress followed on a timeline semaphore; else one fence per mark segment.
  bool timeline = false;
  double budgetMs = 0.0;           // per command buffer; infinity: unbounded
  double longestEstimateMs = 0.0;  // the largest command buffer's estimated time
};

// What the compile's warm-up did (CompileOptions::warmup) and its helper devices
// (CompileOptions::warmupHelpers).
struct WarmupReport {
  bool dispatched = false;  // whether the warm-up dispatches ran
  unsigned devices = 0;     // helpers that opened: none where no warm-up dispatch had to compile
  size_t pipelines = 0;     // that they compiled; the warm-up compiled the rest itself
  std::string failure;      // why a helper stopped early; empty when none did
};

// One of a graph's pipelines and what it cost to make (Executor::pipelineTimings).
struct PipelineTiming {
  std::string shader;
  std::string key;        // shader, read path, specialization constants, binding types, push bytes
  double createMs = 0.0;  // vkCreateComputePipelines, when the Context first made it
  // Its warm-up dispatch, submit to fence, on the device that ran it: on lavapipe with a cold
  // cache, its LLVM compile. 0 without a warm-up.
  double firstDispatchMs = 0.0;
  bool onHelper = false;  // run on a warm-up helper device (CompileOptions::warmupHelpers)
};

// Where each intermediate tensor lives: tensors whose lifetimes do not overlap may share bytes.
struct MemoryPlan {
  struct Slot {
    int tensor = -1;
    int arena = 0;
    uint64_t offset = 0, bytes = 0;
    int firstUse = 0, lastUse = 0;  // node indices; inputs start at -1, outputs end at nodes.size()
    int scratchNode = -1;           // a node's scratch memory (tensor -1): that node
  };
  std::vector<Slot> slots;
  std::vector<uint64_t> arenaBytes;
  uint64_t totalBytes() const;
  uint64_t unaliasedBytes() const;  // what one allocation per tensor would take
};

struct NodeTiming {
  std::string node, op;
  double ms = 0.0;
  double gflop = 0.0;
  // What the node's tensors hold (inputs, constants and output, NC4HW4-padded), in GB: the
  // memory traffic if each is touched once, the denominator of its arithmetic intensity.
  double gbytes = 0.0;
  // Its tensors' shapes and the attributes that change the work (runtime/graph/node_signature.hpp):
  // nodes of one op with the same signature run the same kernel on as much data.
  std::string signature;
};

// One step of compiling a graph and the wall time it took.
struct CompileStage {
  std::string name;
  double ms = 0.0;
};

class Executor {
 public:
  Executor(Context& context, const Graph& graph, const CompileOptions& options = {});
  ~Executor();
  Executor(const Executor&) = delete;
  Executor& operator=(const Executor&) = delete;

  // Called after each of the graph's marks is reached: its label, and which of how many
  // submissions has finished.
  using ProgressFn = std::function<void(const std::string& label, size_t done, size_t total)>;

  // inputs: one HostTensor per graph input, by name, with exactly the declared shape.
  std::map<std::string, HostTensor> run(const std::map<std::string, HostTensor>& inputs,
                                        const ProgressFn& progress = {});

  const MemoryPlan& memoryPlan() const;
  // Per-node GPU times of the last run (empty unless compiled with profile = true).
  const std::vector<NodeTiming>& lastTimings() const;
  uint64_t weightBytes() const;
  size_t pipelineCount() const;
  const SubmissionLayout& submission() const;
  const WarmupReport& warmup() const;
  // Every pipeline of the graph, in the order of their first dispatch.
  const std::vector<PipelineTiming>& pipelineTimings() const;
  // Where the constructor's time went, in order: planning the kernels (and preparing their
  // weights), the precision plan and binding checks, device memory, the weight upload, the
  // pipelines (created on as many threads as the host has), the descriptor sets, the warm-up
  // dispatches (with the helper devices' compiles where they run), recording.
  const std::vector<CompileStage>& compileStages() const;
  // Whether the GEMM convolutions compute in fp16 (CompileOptions::fp16Arithmetic, resolved).
  bool fp16Arithmetic() const;
  // The shaders the named node dispatches, in order ("copy" for a buffer copy); empty for an
  // unknown name. Shows which kernel a layer got on this device.
  std::vector<std::string> shadersOf(const std::string& node) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace cogstereo
