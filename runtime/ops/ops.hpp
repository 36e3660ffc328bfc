#pragma once
// What planning a node produces: the kernels it dispatches (run by the Executor), the constants
// it prepares, its scratch memory and FLOP count. Each op's planner is in ops/<op>.cpp
// (declared by op_table.hpp); planNode picks it by the node's op.
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "cogstereo/context.hpp"
#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "vk/pipeline.hpp"

namespace cogstereo::ops {

struct KernelBinding {
  // A graph tensor (NC4HW4), data the op prepared, or the node's scratch memory.
  enum class Source { Tensor, Prepared, Scratch };
  Source source = Source::Tensor;
  int index = -1;  // tensor id, or index into NodeKernels::prepared or NodeKernels::scratchBytes
  bool write = false;
  // A byte range of a tensor (size 0: all of it), for writes too large for one storage
  // binding: the op then issues one dispatch per range.
  uint64_t byteOffset = 0, byteSize = 0;
};

struct KernelDispatch {
  // A buffer copy instead of a kernel: bindings[0] (read) to bindings[1] (write), same size;
  // the pipeline, push constants and groups are unused. Concat is mostly copies.
  bool copy = false;
  vk::PipelineDesc pipeline;
  std::vector<uint32_t> push;  // push-constant words
  std::vector<KernelBinding> bindings;
  uint32_t groups[3] = {1, 1, 1};
};

// A constant in the layout a kernel reads, derived from the graph's constants (packed or
// Winograd-transformed weights, a bias, a table). One derived from a weight tensor names it by
// `key` (the tensor and the transform), so that the constant pool computes it once for all the
// nodes that share the weight (IGEV's update loop: every unrolled iteration); `make` computes it.
struct PreparedBlob {
  std::string key;  // empty: computed for this node alone, shared only if the same bits recur
  std::function<std::vector<float>()> make;
  bool keepFp32 = false;  // stored as fp32 under Precision::FP16 too (runtime/graph/precision_plan.hpp)
};
PreparedBlob preparedValue(std::vector<float> data);  // already computed, no key

struct NodeKernels {
  std::vector<KernelDispatch> dispatches;
  std::vector<PreparedBlob> prepared;
  // Intermediates passed between this node's dispatches. The memory plan gives each a lifetime
  // of this node alone, so scratch shares bytes with every tensor not live here.
  std::vector<uint64_t> scratchBytes;
  double flops = 0.0;
};

struct PlanOptions {
  const DeviceInfo* device = nullptr;
  bool useSharedMemory = false;
  bool subgroupGemm = true;      // CompileOptions::subgroupGemm
  std::optional<bool> winograd;  // CompileOptions::winograd
  uint64_t maxScratchBytes = 0;  // one scratch buffer at most (CompileOptions::maxArenaBytes); 0: no limit
  // The most GFLOP one dispatch of a long GEMM or attention layer may hold, so that one layer
  // stays within the command-buffer budget (CompileOptions::commandBufferBudgetMs at the device
  // class's assumed rate); such a layer runs as several dispatches over its pixel or query
  // tiles, with the same sums. 0: no bound.
  double maxDispatchGflop = 0.0;
  Precision precision = Precision::FP32;  // CompileOptions::precision
  bool fp16Arithmetic = false;            // CompileOptions::fp16Arithmetic, resolved for the device
};

// How many dispatches a layer of `gflop` needs under options.maxDispatchGflop, at most `tiles`.
int64_t dispatchParts(double gflop, int64_t tiles, const PlanOptions& options);

NodeKernels planNode(const Graph& graph, int node, const PlanOptions& options);

// Why gemm_subgroup.comp cannot run on the device ("" when it can): it needs a CPU driver whose
// SIMD lanes form an 8-wide subgroup with ballot, and a build whose glslang compiled it.
std::string subgroupGemmUnavailable(const DeviceInfo& device);

}  // namespace cogstereo::ops
