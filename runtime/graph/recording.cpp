#include "graph/recording.hpp"

#include <exception>

#include "vk/check.hpp"
#include "vk/recorder.hpp"

namespace cogstereo::graph {

std::vector<size_t> markSegmentEnds(const Graph& graph) {
  std::vector<size_t> ends;
  for (const Graph::Mark& m : graph.marks()) ends.push_back(m.nodeCount);
  if (ends.empty() || ends.back() != graph.nodes().size()) ends.push_back(graph.nodes().size());
  return ends;
}

Recording::Recording(VkDevice device, VkCommandPool commandPool, const Graph& graph,
                     std::vector<CommandBufferSpan> spans, bool timestamps, bool timeline)
    : nodeCount_(graph.nodes().size()), spans_(std::move(spans)) {
  for (const Graph::Mark& m : graph.marks()) segmentLabel_.push_back(m.label);
  segmentLabel_.resize(spans_.back().segment + 1);  // the unlabelled segment after the last mark
  cmds_ = vk::CommandBuffers(device, commandPool, static_cast<uint32_t>(spans_.size()));
  if (timestamps) queries_ = vk::createTimestampQueries(device, static_cast<uint32_t>(nodeCount_ + 1));
  if (timeline)
    semaphore_ = vk::createTimelineSemaphore(device);
  else
    for (size_t i = 0; i < segmentLabel_.size(); ++i) fences_.push_back(vk::createFence(device));
}

void Recording::warmUp(Context::Impl& ctx, const std::vector<Step>& steps, std::span<const size_t> stepIndices) const {
  vk::Recorder rec(cmds_[0]);
  rec.begin();
  for (const size_t i : stepIndices) {
    const Step& s = steps.at(i);
    const uint32_t one[3] = {1, 1, 1};
    rec.dispatch(*s.pipeline, s.set, s.push.data(), one, s.reads, s.writes);
  }
  rec.end();
  ctx.submitAndWait(cmds_[0], "the warm-up dispatches");
  VK_CHECK(vkResetCommandBuffer(cmds_[0], 0));
}

void Recording::record(const std::vector<Step>& steps, const DeviceMemory& memory, bool poison) const {
  const VkQueryPool queries = queries_.get();
  for (size_t i = 0; i < spans_.size(); ++i) {
    vk::Recorder rec(cmds_[i]);
    rec.begin();
    if (i == 0) {
      if (queries) rec.resetQueries(queries, static_cast<uint32_t>(nodeCount_ + 1));
      // A quiet NaN read as one fp32 word or as two fp16 halves (0x7fc0 each), so that poison
      // shows in tensors of either precision.
      constexpr uint32_t kQuietNaN = 0x7fc07fc0u;
      if (poison)
        for (const auto& a : memory.arenas) rec.fill(a.range(), kQuietNaN);
      for (const IoSlot& in : memory.io.inputs) rec.copy(memory.stagingRange(in), memory.tensorRange[in.tensor]);
      if (queries) rec.timestamp(queries, 0);
    }
    for (size_t step = spans_[i].firstStep; step < spans_[i].endStep; ++step) {
      const Step& s = steps[step];
      if (s.copy)
        rec.copy(s.reads[0], s.writes[0]);
      else
        rec.dispatch(*s.pipeline, s.set, s.push.data(), s.groups, s.reads, s.writes);
      const bool lastOfNode = step + 1 == steps.size() || steps[step + 1].node != s.node;
      if (queries && lastOfNode) rec.timestamp(queries, static_cast<uint32_t>(s.node + 1));
    }
    if (i + 1 == spans_.size())
      for (const IoSlot& out : memory.io.outputs) rec.copy(memory.tensorRange[out.tensor], memory.stagingRange(out));
    rec.end();
  }
}

void Recording::submit(Context::Impl& ctx, const Executor::ProgressFn& progress) {
  if (timeline())
    submitTimeline(ctx, progress);
  else
    submitWithFences(ctx, progress);
}

void Recording::reportProgress(size_t segment, const Executor::ProgressFn& progress) const {
  if (progress && !segmentLabel_[segment].empty()) progress(segmentLabel_[segment], segment + 1, segmentLabel_.size());
}

void Recording::submitTimeline(Context::Impl& ctx, const Executor::ProgressFn& progress) {
  const size_t n = spans_.size();
  const VkSemaphore semaphore = semaphore_.get();
  std::vector<uint64_t> values(n);
  std::vector<VkTimelineSemaphoreSubmitInfo> signals(n, {VK_STRUCTURE_TYPE_TIMELINE_SEMAPHORE_SUBMIT_INFO});
  std::vector<VkCommandBuffer> cmds(n);
  std::vector<VkSubmitInfo> batches(n, {VK_STRUCTURE_TYPE_SUBMIT_INFO});
  for (size_t i = 0; i < n; ++i) {
    values[i] = timelineValue_ + i + 1;
    signals[i].signalSemaphoreValueCount = 1;
    signals[i].pSignalSemaphoreValues = &values[i];
    cmds[i] = cmds_[i];
    batches[i].pNext = &signals[i];
    batches[i].commandBufferCount = 1;
    batches[i].pCommandBuffers = &cmds[i];
    batches[i].signalSemaphoreCount = 1;
    batches[i].pSignalSemaphores = &semaphore;
  }
  {
    std::lock_guard lock(ctx.queueMutex);
    vk::check(vkQueueSubmit(ctx.queue, static_cast<uint32_t>(n), batches.data(), VK_NULL_HANDLE), "vkQueueSubmit");
  }
  timelineValue_ += n;
  for (size_t i = 0; i < n; ++i) {
    if (!spans_[i].endsSegment) continue;
    // A failed wait leaves the Context lost: waiting again for the rest would only wait longer.
    ctx.checkWait(ctx.waitForTimeline(semaphore, values[i]), segmentText(spans_[i].segment));
    try {
      reportProgress(spans_[i].segment, progress);
    } catch (...) {
      ctx.waitForTimeline(semaphore, timelineValue_);  // a throwing progress callback leaves nothing running
      throw;
    }
  }
}

std::string Recording::segmentText(size_t segment) const {
  const std::string label = segmentLabel_[segment].empty() ? "" : " ('" + segmentLabel_[segment] + "')";
  return "segment " + std::to_string(segment + 1) + " of " + std::to_string(segmentLabel_.size()) + label +
         " of the graph";
}

void Recording::submitWithFences(Context::Impl& ctx, const Executor::ProgressFn& progress) {
  std::vector<VkCommandBuffer> cmds;
  for (size_t i = 0; i < spans_.size(); ++i) cmds.push_back(cmds_[i]);
  size_t submitted = 0;
  VkResult r = VK_SUCCESS;
  {
    std::lock_guard lock(ctx.queueMutex);
    for (size_t first = 0; first < spans_.size() && r == VK_SUCCESS;) {
      // One batch per command buffer here too, so the budget's cuts stay separate jobs.
      std::vector<VkSubmitInfo> batches;
      size_t i = first;
      do {
        VkSubmitInfo batch{VK_STRUCTURE_TYPE_SUBMIT_INFO};
        batch.commandBufferCount = 1;
        batch.pCommandBuffers = &cmds[i];
        batches.push_back(batch);
      } while (!spans_[i++].endsSegment);
      const VkFence fence = fences_[spans_[first].segment].get();
      r = vkResetFences(ctx.device, 1, &fence);
      if (r == VK_SUCCESS) r = vkQueueSubmit(ctx.queue, static_cast<uint32_t>(batches.size()), batches.data(), fence);
      if (r == VK_SUCCESS) ++submitted;
      first = i;
    }
  }
  // What was queued finishes before any error leaves: its command buffers must not be freed
  // or re-recorded while the device runs them.
  // A throwing progress callback is held back until then.
  // A failed wait leaves the Context lost and the waits after it are skipped.
  std::exception_ptr thrown;
  VkResult waited = VK_SUCCESS;
  size_t failedSegment = 0;
  for (size_t seg = 0; seg < submitted && waited == VK_SUCCESS; ++seg) {
    waited = ctx.waitForFence(fences_[seg].get());
    failedSegment = seg;
    if (waited != VK_SUCCESS || r != VK_SUCCESS || thrown) continue;
    try {
      reportProgress(seg, progress);
    } catch (...) {
      thrown = std::current_exception();
    }
  }
  ctx.checkWait(waited, segmentText(failedSegment));
  vk::check(r, "vkQueueSubmit");
  if (thrown) std::rethrow_exception(thrown);
}

std::vector<double> Recording::nodeMilliseconds(const Context::Impl& ctx) const {
  if (!queries_.get()) return {};
  std::vector<uint64_t> ts(nodeCount_ + 1);
  VK_CHECK(vkGetQueryPoolResults(ctx.device, queries_.get(), 0, static_cast<uint32_t>(ts.size()), ts.size() * 8,
                                 ts.data(), 8, VK_QUERY_RESULT_64_BIT | VK_QUERY_RESULT_WAIT_BIT));
  std::vector<double> ms;
  for (size_t i = 0; i < nodeCount_; ++i)
    ms.push_back(static_cast<double>(ts[i + 1] - ts[i]) * ctx.info.timestampPeriodNs * 1e-6);
  return ms;
}

}  // namespace cogstereo::graph
