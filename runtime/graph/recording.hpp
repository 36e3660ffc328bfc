#pragma once
// The recorded graph: its command buffers (command_buffer_plan.hpp says where a frame is cut),
// the timestamp queries when profiling, and how a frame is submitted. With timeline semaphores a
// frame is one vkQueueSubmit, one batch per command buffer, each batch signalling the next value
// of the recording's semaphore; run() waits for the value ending each mark to report progress,
// while the device goes on. A batch of its own per command buffer keeps each a separate job in
// the kernel driver (Mesa's drivers split a submission at its batches), so the budget bounds
// what a watchdog sees. Without them (many Vulkan 1.1 phones) a frame is one submission per
// mark segment, a batch per command buffer again, each submission with a fence, all queued
// before the first wait. Command buffers run in
// submission order on one queue; each one's end() barrier makes its writes visible to the
// next, so tensors may cross them like any other dependency.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "cogstereo/executor.hpp"
#include "cogstereo/graph.hpp"
#include "graph/command_buffer_plan.hpp"
#include "graph/device_memory.hpp"
#include "graph/step_builder.hpp"
#include "vk/context_impl.hpp"
#include "vk/handles.hpp"

namespace cogstereo::graph {

class Recording {
 public:
  Recording() = default;
  // Allocates the command buffers from commandPool, which must outlive this. spans: from
  // planCommandBuffers() over the graph's markSegmentEnds().
  Recording(VkDevice device, VkCommandPool commandPool, const Graph& graph, std::vector<CommandBufferSpan> spans,
            bool timestamps, bool timeline);

  // A single-group dispatch of each of the given steps, submitted now and waited for: lavapipe
  // compiles a pipeline at its first dispatch (30-150 ms), and that belongs in compile, not in
  // run(). The executor gives each pipeline's first step (graph/compile_ahead.hpp).
  void warmUp(Context::Impl& ctx, const std::vector<Step>& steps, std::span<const size_t> stepIndices) const;
  // The first command buffer starts with the query reset, the NaN fill (poison) and the input
  // copies; the last one ends with the output copies.
  void record(const std::vector<Step>& steps, const DeviceMemory& memory, bool poison) const;
  // Runs one frame; progress is called as each labelled mark segment finishes.
  void submit(Context::Impl& ctx, const Executor::ProgressFn& progress);
  // Each node's GPU time in the last submission, in ms; empty without timestamps.
  std::vector<double> nodeMilliseconds(const Context::Impl& ctx) const;

  const std::vector<CommandBufferSpan>& spans() const { return spans_; }
  bool timeline() const { return semaphore_.get() != VK_NULL_HANDLE; }
  size_t submitsPerFrame() const { return timeline() ? 1 : segmentLabel_.size(); }

 private:
  void submitTimeline(Context::Impl& ctx, const Executor::ProgressFn& progress);
  void submitWithFences(Context::Impl& ctx, const Executor::ProgressFn& progress);
  std::string segmentText(size_t segment) const;  // names a segment in errors
  void reportProgress(size_t segment, const Executor::ProgressFn& progress) const;

  size_t nodeCount_ = 0;
  std::vector<std::string> segmentLabel_;  // per mark segment; "" for the one after the last mark
  std::vector<CommandBufferSpan> spans_;
  vk::QueryPool queries_;  // query 0: before node 0; query i + 1: after node i
  vk::CommandBuffers cmds_;
  vk::Semaphore semaphore_;
  uint64_t timelineValue_ = 0;     // the value the last frame's last batch signalled
  std::vector<vk::Fence> fences_;  // per mark segment, without timeline semaphores
};

// The node count at the end of each mark segment: at each mark, and at the end unless the last
// mark is there.
std::vector<size_t> markSegmentEnds(const Graph& graph);

}  // namespace cogstereo::graph
