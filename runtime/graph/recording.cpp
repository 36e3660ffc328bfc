#include "graph/recording.hpp"

#include <set>

#include "vk/check.hpp"
#include "vk/recorder.hpp"

namespace cogstereo::graph {

Recording::Recording(VkDevice device, VkCommandPool commandPool, const Graph& graph, bool timestamps)
    : nodeCount_(graph.nodes().size()) {
  for (const Graph::Mark& m : graph.marks()) {
    segmentEnd_.push_back(m.nodeCount);
    segmentLabel_.push_back(m.label);
  }
  if (segmentEnd_.empty() || segmentEnd_.back() != nodeCount_) {
    segmentEnd_.push_back(nodeCount_);
    segmentLabel_.push_back("");
  }
  cmds_ = vk::CommandBuffers(device, commandPool, static_cast<uint32_t>(segmentEnd_.size()));
  if (timestamps) queries_ = vk::createTimestampQueries(device, static_cast<uint32_t>(nodeCount_ + 1));
}

void Recording::warmUp(Context::Impl& ctx, const std::vector<Step>& steps) const {
  std::set<const vk::Pipeline*> seen;
  vk::Recorder rec(cmds_[0]);
  rec.begin();
  for (const Step& s : steps) {
    if (s.copy || !seen.insert(s.pipeline).second) continue;
    const uint32_t one[3] = {1, 1, 1};
    rec.dispatch(*s.pipeline, s.set, s.push.data(), one, s.reads, s.writes);
  }
  rec.end();
  ctx.submitAndWait(cmds_[0]);
  VK_CHECK(vkResetCommandBuffer(cmds_[0], 0));
}

void Recording::record(const std::vector<Step>& steps, const DeviceMemory& memory, bool poison) const {
  const VkQueryPool queries = queries_.get();
  size_t step = 0;
  for (size_t seg = 0; seg < cmds_.size(); ++seg) {
    vk::Recorder rec(cmds_[seg]);
    rec.begin();
    if (seg == 0) {
      if (queries) rec.resetQueries(queries, static_cast<uint32_t>(nodeCount_ + 1));
      constexpr uint32_t kQuietNaN = 0x7fc00000u;
      if (poison)
        for (const auto& a : memory.arenas) rec.fill(a.range(), kQuietNaN);
      for (const IoSlot& in : memory.io.inputs) rec.copy(memory.stagingRange(in), memory.tensorRange[in.tensor]);
      if (queries) rec.timestamp(queries, 0);
    }
    for (; step < steps.size() && static_cast<size_t>(steps[step].node) < segmentEnd_[seg]; ++step) {
      const Step& s = steps[step];
      if (s.copy)
        rec.copy(s.reads[0], s.writes[0]);
      else
        rec.dispatch(*s.pipeline, s.set, s.push.data(), s.groups, s.reads, s.writes);
      const bool lastOfNode = step + 1 == steps.size() || steps[step + 1].node != s.node;
      if (queries && lastOfNode) rec.timestamp(queries, static_cast<uint32_t>(s.node + 1));
    }
    if (seg + 1 == cmds_.size())
      for (const IoSlot& out : memory.io.outputs) rec.copy(memory.tensorRange[out.tensor], memory.stagingRange(out));
    rec.end();
  }
}

void Recording::submit(Context::Impl& ctx, const Executor::ProgressFn& progress) const {
  for (size_t seg = 0; seg < cmds_.size(); ++seg) {
    ctx.submitAndWait(cmds_[seg]);
    if (progress && !segmentLabel_[seg].empty()) progress(segmentLabel_[seg], seg + 1, cmds_.size());
  }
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
