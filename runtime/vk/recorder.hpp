#pragma once
// Records copies and dispatches into one command buffer, inserting a barrier only where an
// operation touches bytes that an earlier, not yet synchronised operation wrote (or, for a
// write, read). Tracking is by byte range, so aliased tensors are handled like any other.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <vector>

#include "vk/pipeline.hpp"

namespace cogstereo::vk {

struct BufferRange {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceSize offset = 0, size = 0;
  bool overlaps(const BufferRange& o) const {
    return buffer == o.buffer && offset < o.offset + o.size && o.offset < offset + size;
  }
};

class Recorder {
 public:
  explicit Recorder(VkCommandBuffer cmd) : cmd_(cmd) {}

  void begin();
  void copy(const BufferRange& src, const BufferRange& dst);
  void fill(const BufferRange& dst, uint32_t word);
  void dispatch(const Pipeline& pipeline, VkDescriptorSet set, const void* push, const uint32_t groups[3],
                std::span<const BufferRange> reads, std::span<const BufferRange> writes);
  void resetQueries(VkQueryPool pool, uint32_t count);
  void timestamp(VkQueryPool pool, uint32_t query);
  // Makes every pending write visible to the host (results read after the fence) and to the
  // commands of later submissions (weights uploaded in one, read in the next), and ends.
  void end();

  size_t barrierCount() const { return barriers_; }

 private:
  struct Access {
    BufferRange range;
    VkPipelineStageFlags stage;
    VkAccessFlags access;
  };
  void sync(VkPipelineStageFlags stage, VkAccessFlags readAccess, VkAccessFlags writeAccess,
            std::span<const BufferRange> reads, std::span<const BufferRange> writes);
  void barrier(VkPipelineStageFlags dstStage, VkAccessFlags dstAccess);

  VkCommandBuffer cmd_;
  std::vector<Access> pendingWrites_, pendingReads_;
  size_t barriers_ = 0;
};

}  // namespace cogstereo::vk
