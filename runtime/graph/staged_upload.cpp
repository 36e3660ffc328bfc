#include "graph/staged_upload.hpp"

#include <algorithm>
#include <cstring>

#include "vk/check.hpp"
#include "vk/recorder.hpp"

namespace cogstereo::graph {

StagedUpload::StagedUpload(Context::Impl& ctx, VkCommandPool commandPool, VkDeviceSize chunkBytes)
    : ctx_(ctx),
      halfBytes_(chunkBytes / 2),
      staging_(*ctx.allocator, chunkBytes, vk::MemoryUsage::Staging, "weight upload staging"),
      cmds_(ctx.device, commandPool, 2) {
  for (int i = 0; i < 2; ++i) fences_.push_back(vk::createFence(ctx.device));
}

StagedUpload::~StagedUpload() {
  for (size_t h = 0; h < 2; ++h)
    if (halves_[h].inFlight) ctx_.waitForFence(fences_[h].get());
  ctx_.settleIfLost();
}

void StagedUpload::write(const void* bytes, VkDeviceSize size, const vk::BufferRange& dst) {
  const char* src = static_cast<const char*>(bytes);
  for (VkDeviceSize done = 0; done < size;) {
    Half& half = halves_[current_];
    if (half.used == halfBytes_) {
      submit(current_);
      current_ ^= 1;
      wait(current_);
      continue;
    }
    const VkDeviceSize n = std::min(size - done, halfBytes_ - half.used);
    const VkDeviceSize at = current_ * halfBytes_ + half.used;
    std::memcpy(static_cast<char*>(staging_->mapped) + at, src + done, n);
    half.copies.push_back({{staging_->buffer, staging_->offset + at, n}, {dst.buffer, dst.offset + done, n}});
    half.used += n;
    done += n;
  }
}

void StagedUpload::finish() {
  submit(current_);
  wait(0);
  wait(1);
}

void StagedUpload::submit(size_t h) {
  Half& half = halves_[h];
  if (half.copies.empty()) return;
  VK_CHECK(vkResetCommandBuffer(cmds_[h], 0));
  vk::Recorder rec(cmds_[h]);
  rec.begin();
  for (const auto& [from, to] : half.copies) rec.copy(from, to);
  rec.end();  // makes the copies visible to the kernels of later submissions
  const VkFence fence = fences_[h].get();
  VK_CHECK(vkResetFences(ctx_.device, 1, &fence));
  const VkCommandBuffer cmd = cmds_[h];
  VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
  si.commandBufferCount = 1;
  si.pCommandBuffers = &cmd;
  {
    std::lock_guard lock(ctx_.queueMutex);
    vk::check(vkQueueSubmit(ctx_.queue, 1, &si, fence), "vkQueueSubmit (weight upload)");
  }
  half.inFlight = true;
  ++submissions_;
}

void StagedUpload::wait(size_t h) {
  Half& half = halves_[h];
  if (half.inFlight) {
    half.inFlight = false;  // after a failed wait the Context is lost: the destructor need not wait again
    ctx_.checkWait(ctx_.waitForFence(fences_[h].get()), "a weight upload");
  }
  half.used = 0;
  half.copies.clear();
}

}  // namespace cogstereo::graph
