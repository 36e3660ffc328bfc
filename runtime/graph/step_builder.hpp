#pragma once
// Steps: what the command buffers record, one per kernel dispatch, in node order, each with
// its binding ranges resolved and its descriptor set written, so that recording only replays.
#include <cstdint>
#include <set>
#include <vector>

#include "cogstereo/graph.hpp"
#include "graph/compile_ahead.hpp"
#include "graph/constant_pool.hpp"
#include "graph/device_memory.hpp"
#include "graph/precision_plan.hpp"
#include "ops/ops.hpp"
#include "vk/context_impl.hpp"
#include "vk/handles.hpp"
#include "vk/pipeline.hpp"

namespace cogstereo::graph {

struct Step {
  int node = -1;
  bool copy = false;  // a buffer copy from reads[0] to writes[0], no pipeline
  const vk::Pipeline* pipeline = nullptr;
  VkDescriptorSet set = VK_NULL_HANDLE;
  std::vector<uint32_t> push;
  uint32_t groups[3] = {1, 1, 1};
  std::vector<vk::BufferRange> reads, writes;
};

struct StepList {
  std::vector<vk::BufferView> views;  // declared before the pool: its sets name these views
  vk::DescriptorPool descriptors;
  std::vector<Step> steps;
  std::set<const vk::Pipeline*> pipelines;
  std::vector<AheadDispatch> firstDispatches;  // each pipeline's first, for compileAhead
};

// One pass over every node's dispatches. Binding limits must have been checked already
// (binding_limits.hpp): this pass needs the memory that check protects. Every bound offset is
// checked against the planned device's alignment, so a sub-range that would be misaligned on a
// stricter GPU fails under its profile too, not only on that GPU.
// Texel views of fp16 buffers (precision) get the R16G16B16A16_SFLOAT format.
StepList buildSteps(Context::Impl& ctx, const Graph& graph, const std::vector<ops::NodeKernels>& kernels,
                    const ConstantPool& constants, const PrecisionPlan& precision, const DeviceMemory& memory,
                    const DeviceInfo& device);

}  // namespace cogstereo::graph
