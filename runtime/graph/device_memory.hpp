#pragma once
// Where a compiled graph's tensors live, constants aside (constant_pool.hpp): activations and
// each node's scratch in arenas planned by lifetime (memory_plan.hpp), and the graph's inputs
// and outputs in one host-visible staging range that run() packs and unpacks.
#include <cstdint>
#include <string>
#include <vector>

#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "graph/precision_plan.hpp"
#include "ops/ops.hpp"
#include "vk/context_impl.hpp"
#include "vk/handles.hpp"

namespace cogstereo::graph {

struct IoSlot {
  std::string name;
  int tensor = -1;
  Shape shape;
  VkDeviceSize stagingOffset = 0, bytes = 0;
};

struct IoSlots {
  std::vector<IoSlot> inputs, outputs;
};

// The graph's inputs (in tensor order) and outputs (by name); throws when it declares no outputs.
IoSlots findIoSlots(const Graph& graph);

struct DeviceMemory {
  MemoryPlan plan;
  std::vector<vk::OwnedAllocation> arenas;
  std::vector<vk::BufferRange> tensorRange;                // per graph tensor; empty for constants
  std::vector<std::vector<vk::BufferRange>> scratchRange;  // per node, per scratch index
  IoSlots io;
  VkDeviceSize stagingBytes = 0;
  vk::OwnedAllocation staging;

  vk::BufferRange stagingRange(const IoSlot& slot) const {
    return {staging->buffer, staging->offset + slot.stagingOffset, slot.bytes};
  }
  float* stagingHost(const IoSlot& slot) const {
    return reinterpret_cast<float*>(static_cast<char*>(staging->mapped) + slot.stagingOffset);
  }
};

// Plans the arenas (none over maxArenaBytes, the planned device's maxMemoryAllocationSize or the
// caller's bound; 0, from a driver that reports none: 1 GiB, Vulkan's minimum), every tensor and
// scratch range at a multiple of alignment (the planned device's offsetAlignment()), and the io
// staging layout at multiples of stagingAlignment. Nothing is allocated yet.
DeviceMemory planDeviceMemory(const Graph& graph, const std::vector<ops::NodeKernels>& kernels,
                              const PrecisionPlan& precision, IoSlots io, uint64_t alignment, uint64_t maxArenaBytes,
                              uint64_t stagingAlignment);
// Allocates the planned arenas and staging range and fills the tensor and scratch ranges.
void allocateDeviceMemory(vk::Allocator& allocator, const Graph& graph, const std::vector<ops::NodeKernels>& kernels,
                          const PrecisionPlan& precision, DeviceMemory& m);

}  // namespace cogstereo::graph
