#pragma once
// Move-only owners for the Vulkan objects an Executor creates. Each one releases its object when
// it is destroyed or moved over, so every path out of a compile, an error halfway included,
// cleans up without a hand-written free. The device, pool or allocator an owner came from must
// outlive it. A class holding several owners declares each after what it depends on, so that it
// goes first: command buffers after their pool, a descriptor pool (and so its sets) after the
// buffer views the sets name, views and descriptor pools after the memory they refer to.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "vk/allocator.hpp"
#include "vk/recorder.hpp"

namespace cogstereo::vk {

// A handle that vkDestroy<Type>(device, handle, nullptr) releases.
template <typename Handle, auto Destroy>
class DeviceObject {
 public:
  DeviceObject() = default;
  DeviceObject(VkDevice device, Handle handle) : device_(device), handle_(handle) {}
  DeviceObject(DeviceObject&& other) noexcept
      : device_(other.device_), handle_(std::exchange(other.handle_, Handle{})) {}
  DeviceObject& operator=(DeviceObject&& other) noexcept {
    if (this != &other) {
      release();
      device_ = other.device_;
      handle_ = std::exchange(other.handle_, Handle{});
    }
    return *this;
  }
  ~DeviceObject() { release(); }

  Handle get() const { return handle_; }

 private:
  void release() {
    if (handle_ != Handle{}) Destroy(device_, handle_, nullptr);
    handle_ = Handle{};
  }
  VkDevice device_ = VK_NULL_HANDLE;
  Handle handle_{};
};

using CommandPool = DeviceObject<VkCommandPool, vkDestroyCommandPool>;
using QueryPool = DeviceObject<VkQueryPool, vkDestroyQueryPool>;
// Its descriptor sets are freed with it; none is freed alone.
using DescriptorPool = DeviceObject<VkDescriptorPool, vkDestroyDescriptorPool>;
using BufferView = DeviceObject<VkBufferView, vkDestroyBufferView>;
using Semaphore = DeviceObject<VkSemaphore, vkDestroySemaphore>;
using Fence = DeviceObject<VkFence, vkDestroyFence>;

// A pool whose command buffers can be reset one by one (warm-up re-records its buffer).
CommandPool createCommandPool(VkDevice device, uint32_t queueFamily);
QueryPool createTimestampQueries(VkDevice device, uint32_t count);
DescriptorPool createDescriptorPool(VkDevice device, uint32_t maxSets, std::span<const VkDescriptorPoolSize> sizes);
// Room for maxSets sets holding texel (uniform texel buffer) and storage descriptors in all.
DescriptorPool createDescriptorPool(VkDevice device, uint32_t maxSets, uint32_t texel, uint32_t storage);
VkDescriptorSet allocateDescriptorSet(VkDevice device, VkDescriptorPool pool, VkDescriptorSetLayout layout);
// Needs the timelineSemaphore feature enabled on the device.
Semaphore createTimelineSemaphore(VkDevice device);
Fence createFence(VkDevice device);
// The format of every texel binding of ours, vec4 texels: R32G32B32A32_SFLOAT, or
// R16G16B16A16_SFLOAT for an fp16 tensor.
VkFormat texelFormat(bool half);
BufferView createTexelView(VkDevice device, const BufferRange& range, VkFormat format = texelFormat(false));

// One binding of a descriptor set: range through a texel view of texelFormat, or, with
// VK_FORMAT_UNDEFINED, as a storage buffer.
struct SetBinding {
  BufferRange range;
  VkFormat texelFormat = VK_FORMAT_UNDEFINED;
};
// Writes bindings 0..n-1 of set; the texel views they need are appended to views, which must
// outlive the set's use.
void writeDescriptorSet(VkDevice device, VkDescriptorSet set, std::span<const SetBinding> bindings,
                        std::vector<BufferView>& views);

// Primary command buffers allocated from one pool together, and freed together.
class CommandBuffers {
 public:
  CommandBuffers() = default;
  CommandBuffers(VkDevice device, VkCommandPool pool, uint32_t count);
  CommandBuffers(CommandBuffers&& other) noexcept { *this = std::move(other); }
  CommandBuffers& operator=(CommandBuffers&& other) noexcept;
  ~CommandBuffers() { release(); }

  VkCommandBuffer operator[](size_t i) const { return buffers_[i]; }
  size_t size() const { return buffers_.size(); }

 private:
  void release();
  VkDevice device_ = VK_NULL_HANDLE;
  VkCommandPool pool_ = VK_NULL_HANDLE;
  std::vector<VkCommandBuffer> buffers_;
};

// A range from the Allocator, given back to it by the destructor.
class OwnedAllocation {
 public:
  OwnedAllocation() = default;
  // what: names the request in the error raised when memory runs out.
  OwnedAllocation(Allocator& allocator, VkDeviceSize size, MemoryUsage usage, const std::string& what)
      : allocator_(&allocator), allocation_(allocator.allocate(size, usage, what)) {}
  OwnedAllocation(OwnedAllocation&& other) noexcept
      : allocator_(other.allocator_), allocation_(std::exchange(other.allocation_, Allocation{})) {}
  OwnedAllocation& operator=(OwnedAllocation&& other) noexcept {
    if (this != &other) {
      release();
      allocator_ = other.allocator_;
      allocation_ = std::exchange(other.allocation_, Allocation{});
    }
    return *this;
  }
  ~OwnedAllocation() { release(); }

  const Allocation& operator*() const { return allocation_; }
  const Allocation* operator->() const { return &allocation_; }
  // All of it, for copies and fills.
  BufferRange range() const { return {allocation_.buffer, allocation_.offset, allocation_.size}; }

 private:
  void release() {
    if (allocation_.valid()) allocator_->free(allocation_);
    allocation_ = {};
  }
  Allocator* allocator_ = nullptr;
  Allocation allocation_;
};

}  // namespace cogstereo::vk
