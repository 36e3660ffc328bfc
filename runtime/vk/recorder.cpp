#include "vk/recorder.hpp"

#include "vk/check.hpp"

namespace cogstereo::vk {

namespace {
// Every barrier is made visible to all the stages this recorder uses, so that once a barrier
// is recorded nothing before it needs tracking any more.
constexpr VkPipelineStageFlags kWorkStages = VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT | VK_PIPELINE_STAGE_TRANSFER_BIT;
constexpr VkAccessFlags kWorkAccess =
    VK_ACCESS_SHADER_READ_BIT | VK_ACCESS_SHADER_WRITE_BIT | VK_ACCESS_TRANSFER_READ_BIT | VK_ACCESS_TRANSFER_WRITE_BIT;
}  // namespace

void Recorder::begin() {
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  VK_CHECK(vkBeginCommandBuffer(cmd_, &bi));
  pendingWrites_.clear();
  pendingReads_.clear();
  barriers_ = 0;
}

void Recorder::barrier(VkPipelineStageFlags dstStage, VkAccessFlags dstAccess) {
  VkPipelineStageFlags srcStage = 0;
  VkAccessFlags srcAccess = 0;
  for (const Access& a : pendingWrites_) {
    srcStage |= a.stage;
    srcAccess |= a.access;
  }
  for (const Access& a : pendingReads_) srcStage |= a.stage;  // execution dependency only
  if (!srcStage) srcStage = VK_PIPELINE_STAGE_TOP_OF_PIPE_BIT;
  VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
  mb.srcAccessMask = srcAccess;
  mb.dstAccessMask = dstAccess;
  vkCmdPipelineBarrier(cmd_, srcStage, dstStage, 0, 1, &mb, 0, nullptr, 0, nullptr);
  pendingWrites_.clear();
  pendingReads_.clear();
  ++barriers_;
}

void Recorder::sync(VkPipelineStageFlags stage, VkAccessFlags readAccess, VkAccessFlags writeAccess,
                    std::span<const BufferRange> reads, std::span<const BufferRange> writes) {
  bool hazard = false;
  for (const BufferRange& r : reads)
    for (const Access& w : pendingWrites_) hazard = hazard || r.overlaps(w.range);  // read after write
  for (const BufferRange& wr : writes) {
    for (const Access& w : pendingWrites_) hazard = hazard || wr.overlaps(w.range);  // write after write
    for (const Access& r : pendingReads_) hazard = hazard || wr.overlaps(r.range);   // write after read
  }
  if (hazard) barrier(kWorkStages, kWorkAccess);
  for (const BufferRange& r : reads) pendingReads_.push_back({r, stage, readAccess});
  for (const BufferRange& w : writes) pendingWrites_.push_back({w, stage, writeAccess});
}

void Recorder::copy(const BufferRange& src, const BufferRange& dst) {
  const BufferRange reads[] = {src};
  const BufferRange writes[] = {dst};
  sync(VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, reads, writes);
  VkBufferCopy region{src.offset, dst.offset, src.size < dst.size ? src.size : dst.size};
  vkCmdCopyBuffer(cmd_, src.buffer, dst.buffer, 1, &region);
}

void Recorder::fill(const BufferRange& dst, uint32_t word) {
  const BufferRange writes[] = {dst};
  sync(VK_PIPELINE_STAGE_TRANSFER_BIT, VK_ACCESS_TRANSFER_READ_BIT, VK_ACCESS_TRANSFER_WRITE_BIT, {}, writes);
  vkCmdFillBuffer(cmd_, dst.buffer, dst.offset, dst.size, word);
}

void Recorder::dispatch(const Pipeline& pipeline, VkDescriptorSet set, const void* push, const uint32_t groups[3],
                        std::span<const BufferRange> reads, std::span<const BufferRange> writes) {
  sync(VK_PIPELINE_STAGE_COMPUTE_SHADER_BIT, VK_ACCESS_SHADER_READ_BIT, VK_ACCESS_SHADER_WRITE_BIT, reads, writes);
  vkCmdBindPipeline(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.pipeline);
  vkCmdBindDescriptorSets(cmd_, VK_PIPELINE_BIND_POINT_COMPUTE, pipeline.layout, 0, 1, &set, 0, nullptr);
  if (pipeline.desc.pushBytes)
    vkCmdPushConstants(cmd_, pipeline.layout, VK_SHADER_STAGE_COMPUTE_BIT, 0, pipeline.desc.pushBytes, push);
  vkCmdDispatch(cmd_, groups[0], groups[1], groups[2]);
}

void Recorder::resetQueries(VkQueryPool pool, uint32_t count) { vkCmdResetQueryPool(cmd_, pool, 0, count); }

void Recorder::timestamp(VkQueryPool pool, uint32_t query) {
  vkCmdWriteTimestamp(cmd_, VK_PIPELINE_STAGE_BOTTOM_OF_PIPE_BIT, pool, query);
}

void Recorder::end() {
  if (!pendingWrites_.empty()) {
    VkMemoryBarrier mb{VK_STRUCTURE_TYPE_MEMORY_BARRIER};
    mb.srcAccessMask = kWorkAccess;
    mb.dstAccessMask = VK_ACCESS_HOST_READ_BIT | kWorkAccess;
    vkCmdPipelineBarrier(cmd_, kWorkStages, VK_PIPELINE_STAGE_HOST_BIT | kWorkStages, 0, 1, &mb, 0, nullptr, 0,
                         nullptr);
    ++barriers_;
  }
  VK_CHECK(vkEndCommandBuffer(cmd_));
}

}  // namespace cogstereo::vk
