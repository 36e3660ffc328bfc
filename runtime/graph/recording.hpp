#pragma once
// The recorded graph: one command buffer per segment between the graph's marks (one when it
// has none), so run() can report progress between submissions, and the timestamp queries
// when profiling. Segments run in submission order on one queue; each one's end() barrier makes
// its writes visible to the next, so tensors may cross segments like any other dependency.
#include <cstdint>
#include <string>
#include <vector>

#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "graph/device_memory.hpp"
#include "graph/step_builder.hpp"
#include "vk/context_impl.hpp"
#include "vk/handles.hpp"

namespace cogstereo::graph {

class Recording {
 public:
  Recording() = default;
  // Allocates the command buffers from commandPool, which must outlive this.
  Recording(VkDevice device, VkCommandPool commandPool, const Graph& graph, bool timestamps);

  // One single-group dispatch per pipeline, submitted now: lavapipe compiles a pipeline at its
  // first dispatch (30-150 ms), and that belongs in compile, not in run().
  void warmUp(Context::Impl& ctx, const std::vector<Step>& steps) const;
  // Segment 0 starts with the query reset, the NaN fill (poison) and the input copies; the last
  // one ends with the output copies.
  void record(const std::vector<Step>& steps, const DeviceMemory& memory, bool poison) const;
  void submit(Context::Impl& ctx, const Executor::ProgressFn& progress) const;
  // Each node's GPU time in the last submission, in ms; empty without timestamps.
  std::vector<double> nodeMilliseconds(const Context::Impl& ctx) const;

 private:
  size_t nodeCount_ = 0;
  std::vector<size_t> segmentEnd_;  // node count at the end of each segment
  std::vector<std::string> segmentLabel_;
  vk::QueryPool queries_;  // query 0: before node 0; query i + 1: after node i
  vk::CommandBuffers cmds_;
};

}  // namespace cogstereo::graph
