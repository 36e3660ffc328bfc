#pragma once
// Uploads to device memory the host cannot map (discrete GPUs): data is packed back to back into
// one half of a staging allocation, and one submission copies a whole half to its destinations,
// while the host fills the other half. A model's weights are then a few submissions, not one per
// tensor, and the host never waits for a copy it could overlap.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <vector>

#include "vk/context_impl.hpp"
#include "vk/handles.hpp"

namespace cogstereo::graph {

class StagedUpload {
 public:
  // chunkBytes: the whole staging allocation, two halves; the default, 64 MiB, keeps a large
  // model from doubling its host-visible memory.
  StagedUpload(Context::Impl& ctx, VkCommandPool commandPool, VkDeviceSize chunkBytes = 64ull << 20);
  ~StagedUpload();  // waits for copies still in flight
  StagedUpload(const StagedUpload&) = delete;
  StagedUpload& operator=(const StagedUpload&) = delete;

  // Queues bytes for dst, split over halves where it is larger than one.
  void write(const void* bytes, VkDeviceSize size, const vk::BufferRange& dst);
  // Submits what is queued and waits for every copy; throws cogstereo::Error on a device error.
  void finish();
  size_t submissions() const { return submissions_; }

 private:
  struct Half {
    VkDeviceSize used = 0;
    std::vector<std::pair<vk::BufferRange, vk::BufferRange>> copies;  // staging -> destination
    bool inFlight = false;
  };
  void submit(size_t h);
  void wait(size_t h);

  Context::Impl& ctx_;
  VkDeviceSize halfBytes_;
  vk::OwnedAllocation staging_;
  vk::CommandBuffers cmds_;  // one per half
  std::vector<vk::Fence> fences_;
  Half halves_[2];
  size_t current_ = 0, submissions_ = 0;
};

}  // namespace cogstereo::graph
