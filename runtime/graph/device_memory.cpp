#include "graph/device_memory.hpp"

#include <algorithm>
#include <cstdint>

#include "cogstereo/error.hpp"
#include "graph/byte_sizes.hpp"
#include "graph/memory_plan.hpp"
#include "ops/layout.hpp"

namespace cogstereo::graph {

IoSlots findIoSlots(const Graph& graph) {
  IoSlots io;
  const auto& tensors = graph.tensors();
  for (size_t t = 0; t < tensors.size(); ++t)
    if (tensors[t].kind == TensorKind::Input)
      io.inputs.push_back({tensors[t].name, static_cast<int>(t), tensors[t].shape});
  for (const auto& [name, id] : graph.outputs()) io.outputs.push_back({name, id, tensors[id].shape});
  if (io.outputs.empty())
    throw Error(ErrorKind::InvalidArgument, "the graph declares no outputs; call Graph::output()");
  return io;
}

namespace {
// One request per non-constant tensor, live from its first to its last use, then one per
// scratch buffer, live at its node alone.
std::vector<PlanRequest> lifetimeRequests(const Graph& graph, const std::vector<ops::NodeKernels>& kernels,
                                          const PrecisionPlan& precision, const IoSlots& io) {
  const auto& tensors = graph.tensors();
  const auto& nodes = graph.nodes();
  const int end = static_cast<int>(nodes.size());
  std::vector<int> first(tensors.size(), INT32_MAX), last(tensors.size(), -1);
  // Inputs are live from the upload (before node 0); an input nobody reads still gets a slot.
  for (size_t t = 0; t < tensors.size(); ++t)
    if (tensors[t].kind == TensorKind::Input) first[t] = last[t] = -1;
  for (int i = 0; i < end; ++i) {
    for (int in : nodes[i].inputs) last[in] = std::max(last[in], i);
    first[nodes[i].output] = std::min(first[nodes[i].output], i);
    last[nodes[i].output] = std::max(last[nodes[i].output], i);
  }
  for (const IoSlot& o : io.outputs) last[o.tensor] = end;

  std::vector<PlanRequest> requests;
  for (size_t t = 0; t < tensors.size(); ++t) {
    if (tensors[t].kind == TensorKind::Constant) continue;
    requests.push_back({static_cast<int>(t), precision.tensorBytes(graph, static_cast<int>(t)), first[t], last[t]});
  }
  for (int i = 0; i < end; ++i)
    for (uint64_t bytes : kernels[i].scratchBytes) requests.push_back({-1, bytes, i, i, i});
  return requests;
}
}  // namespace

DeviceMemory planDeviceMemory(const Graph& graph, const std::vector<ops::NodeKernels>& kernels,
                              const PrecisionPlan& precision, IoSlots io, uint64_t alignment, uint64_t maxArenaBytes,
                              uint64_t stagingAlignment) {
  DeviceMemory m;
  m.plan = planMemory(lifetimeRequests(graph, kernels, precision, io), alignment,
                      maxArenaBytes ? maxArenaBytes : 1ull << 30);
  for (auto* list : {&io.inputs, &io.outputs})
    for (IoSlot& slot : *list) {
      slot.bytes = static_cast<VkDeviceSize>(ops::packedBytes(slot.shape));
      slot.stagingOffset = m.stagingBytes;
      m.stagingBytes = alignUp(m.stagingBytes + slot.bytes, stagingAlignment);
    }
  m.io = std::move(io);
  return m;
}

void allocateDeviceMemory(vk::Allocator& allocator, const Graph& graph, const std::vector<ops::NodeKernels>& kernels,
                          const PrecisionPlan& precision, DeviceMemory& m) {
  for (size_t a = 0; a < m.plan.arenaBytes.size(); ++a)
    m.arenas.emplace_back(
        allocator, m.plan.arenaBytes[a], vk::MemoryUsage::Device,
        "activation arena " + std::to_string(a + 1) + " of " + std::to_string(m.plan.arenaBytes.size()));

  m.tensorRange.assign(graph.tensors().size(), {});
  m.scratchRange.assign(graph.nodes().size(), {});
  for (const auto& s : m.plan.slots) {  // in request order: a node's scratch comes in index order
    const vk::Allocation& arena = *m.arenas[s.arena];
    const VkDeviceSize offset = arena.offset + s.offset;
    if (s.tensor >= 0) {
      m.tensorRange[s.tensor] = {arena.buffer, offset, precision.tensorBytes(graph, s.tensor)};
    } else {
      std::vector<vk::BufferRange>& node = m.scratchRange[s.scratchNode];
      node.push_back({arena.buffer, offset, kernels[s.scratchNode].scratchBytes[node.size()]});
    }
  }
  m.staging = vk::OwnedAllocation(allocator, m.stagingBytes, vk::MemoryUsage::Staging, "input/output staging");
}

}  // namespace cogstereo::graph
