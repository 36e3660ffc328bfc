#pragma once
// Context internals shared by the runtime: the Vulkan handles and the per-device services.
#include <vulkan/vulkan.h>

#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "cogstereo/context.hpp"

namespace cogstereo::vk {
class Allocator;
class PipelineRegistry;
class PersistentPipelineCache;
}  // namespace cogstereo::vk

namespace cogstereo {

struct Context::Impl {
  VkInstance instance = VK_NULL_HANDLE;
  VkDebugUtilsMessengerEXT messenger = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  VkQueue queue = VK_NULL_HANDLE;
  uint32_t queueFamily = 0;
  DeviceInfo info;
  bool validation = false;

  std::mutex queueMutex;  // vkQueueSubmit needs external synchronisation
  mutable std::mutex messagesMutex;
  std::vector<std::string> messages;

  std::unique_ptr<vk::Allocator> allocator;
  std::unique_ptr<vk::PersistentPipelineCache> pipelineCache;
  std::unique_ptr<vk::PipelineRegistry> pipelines;

  ~Impl();
  // Submits one command buffer and waits for it.
  void submitAndWait(VkCommandBuffer cmd);
};

}  // namespace cogstereo
