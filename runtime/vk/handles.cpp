#include "vk/handles.hpp"

#include "vk/check.hpp"

namespace cogstereo::vk {

CommandPool createCommandPool(VkDevice device, uint32_t queueFamily) {
  VkCommandPoolCreateInfo ci{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  ci.flags = VK_COMMAND_POOL_CREATE_RESET_COMMAND_BUFFER_BIT;
  ci.queueFamilyIndex = queueFamily;
  VkCommandPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateCommandPool(device, &ci, nullptr, &pool));
  return {device, pool};
}

QueryPool createTimestampQueries(VkDevice device, uint32_t count) {
  VkQueryPoolCreateInfo ci{VK_STRUCTURE_TYPE_QUERY_POOL_CREATE_INFO};
  ci.queryType = VK_QUERY_TYPE_TIMESTAMP;
  ci.queryCount = count;
  VkQueryPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateQueryPool(device, &ci, nullptr, &pool));
  return {device, pool};
}

DescriptorPool createDescriptorPool(VkDevice device, uint32_t maxSets, std::span<const VkDescriptorPoolSize> sizes) {
  VkDescriptorPoolCreateInfo ci{VK_STRUCTURE_TYPE_DESCRIPTOR_POOL_CREATE_INFO};
  ci.maxSets = maxSets;
  ci.poolSizeCount = static_cast<uint32_t>(sizes.size());
  ci.pPoolSizes = sizes.data();
  VkDescriptorPool pool = VK_NULL_HANDLE;
  VK_CHECK(vkCreateDescriptorPool(device, &ci, nullptr, &pool));
  return {device, pool};
}

DescriptorPool createDescriptorPool(VkDevice device, uint32_t maxSets, uint32_t texel, uint32_t storage) {
  std::vector<VkDescriptorPoolSize> sizes;
  if (texel) sizes.push_back({VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, texel});
  if (storage) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, storage});
  return createDescriptorPool(device, maxSets, sizes);
}

VkDescriptorSet allocateDescriptorSet(VkDevice device, VkDescriptorPool pool, VkDescriptorSetLayout layout) {
  VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
  ai.descriptorPool = pool;
  ai.descriptorSetCount = 1;
  ai.pSetLayouts = &layout;
  VkDescriptorSet set = VK_NULL_HANDLE;
  VK_CHECK(vkAllocateDescriptorSets(device, &ai, &set));
  return set;
}

Semaphore createTimelineSemaphore(VkDevice device) {
  VkSemaphoreTypeCreateInfo type{VK_STRUCTURE_TYPE_SEMAPHORE_TYPE_CREATE_INFO};
  type.semaphoreType = VK_SEMAPHORE_TYPE_TIMELINE;
  VkSemaphoreCreateInfo ci{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  ci.pNext = &type;
  VkSemaphore semaphore = VK_NULL_HANDLE;
  VK_CHECK(vkCreateSemaphore(device, &ci, nullptr, &semaphore));
  return {device, semaphore};
}

Fence createFence(VkDevice device) {
  VkFenceCreateInfo ci{VK_STRUCTURE_TYPE_FENCE_CREATE_INFO};
  VkFence fence = VK_NULL_HANDLE;
  VK_CHECK(vkCreateFence(device, &ci, nullptr, &fence));
  return {device, fence};
}

VkFormat texelFormat(bool half) { return half ? VK_FORMAT_R16G16B16A16_SFLOAT : VK_FORMAT_R32G32B32A32_SFLOAT; }

BufferView createTexelView(VkDevice device, const BufferRange& range, VkFormat format) {
  VkBufferViewCreateInfo ci{VK_STRUCTURE_TYPE_BUFFER_VIEW_CREATE_INFO};
  ci.buffer = range.buffer;
  ci.format = format;
  ci.offset = range.offset;
  ci.range = range.size;
  VkBufferView view = VK_NULL_HANDLE;
  VK_CHECK(vkCreateBufferView(device, &ci, nullptr, &view));
  return {device, view};
}

void writeDescriptorSet(VkDevice device, VkDescriptorSet set, std::span<const SetBinding> bindings,
                        std::vector<BufferView>& views) {
  const size_t n = bindings.size();
  std::vector<VkWriteDescriptorSet> writes(n, {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET});
  std::vector<VkDescriptorBufferInfo> bufferInfo(n);
  std::vector<VkBufferView> viewInfo(n);
  for (size_t b = 0; b < n; ++b) {
    const BufferRange& r = bindings[b].range;
    writes[b].dstSet = set;
    writes[b].dstBinding = static_cast<uint32_t>(b);
    writes[b].descriptorCount = 1;
    if (bindings[b].texelFormat != VK_FORMAT_UNDEFINED) {
      views.push_back(createTexelView(device, r, bindings[b].texelFormat));
      viewInfo[b] = views.back().get();
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
      writes[b].pTexelBufferView = &viewInfo[b];
    } else {
      bufferInfo[b] = {r.buffer, r.offset, r.size};
      writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
      writes[b].pBufferInfo = &bufferInfo[b];
    }
  }
  vkUpdateDescriptorSets(device, static_cast<uint32_t>(n), writes.data(), 0, nullptr);
}

CommandBuffers::CommandBuffers(VkDevice device, VkCommandPool pool, uint32_t count)
    : device_(device), pool_(pool), buffers_(count) {
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = count;
  VK_CHECK(vkAllocateCommandBuffers(device, &ai, buffers_.data()));
}

CommandBuffers& CommandBuffers::operator=(CommandBuffers&& other) noexcept {
  if (this != &other) {
    release();
    device_ = other.device_;
    pool_ = other.pool_;
    buffers_ = std::exchange(other.buffers_, {});
  }
  return *this;
}

void CommandBuffers::release() {
  if (!buffers_.empty()) vkFreeCommandBuffers(device_, pool_, static_cast<uint32_t>(buffers_.size()), buffers_.data());
  buffers_.clear();
}

}  // namespace cogstereo::vk
