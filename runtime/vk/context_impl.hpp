#pragma once
// Context internals shared by the runtime: the Vulkan handles and the per-device services.
#include <vulkan/vulkan.h>

#include <atomic>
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

  // Every wait for the device is bounded by gpuTimeoutNs (ContextOptions::gpuTimeoutSeconds).
  // A wait that times out or finds the device lost marks the Context lost: what it had queued
  // may still be running or gone, so nothing more is submitted on it (vk/device_wait.cpp).
  uint64_t gpuTimeoutNs = 0;
  std::atomic<bool> lost{false};
  mutable std::mutex lostMutex;
  std::string lostBecause;  // what the wait that lost the Context found
  // A test hook (COGSTEREO_SIMULATE_GPU_FAULT): the atWait-th wait, counted from 1, reports
  // result once the real wait has finished.
  struct SimulatedFault {
    VkResult result = VK_SUCCESS;
    int atWait = 0;
  } simulatedFault;
  std::atomic<int> waits{0};

  ~Impl();
  // Submits one command buffer and waits for it; what names it in errors.
  void submitAndWait(VkCommandBuffer cmd, const std::string& what);
  // Wait within the timeout: VK_SUCCESS, or the failure (VK_TIMEOUT, VK_ERROR_DEVICE_LOST, ...),
  // after which the Context is lost. Callers that must wait for several things wait for all
  // before they report the first failure with checkWait.
  VkResult waitForFence(VkFence fence);
  VkResult waitForTimeline(VkSemaphore semaphore, uint64_t value);
  // Throws the error for a failed wait; what names what was waited for.
  void checkWait(VkResult result, const std::string& what) const;
  // Throws once a wait has lost the Context: called before anything is submitted.
  void checkUsable() const;
  // After a loss, before the objects a lost wait was for are destroyed: waits (unbounded) for
  // the device to finish or be reset, so nothing is freed while it still runs.
  void settleIfLost();

 private:
  VkResult afterWait(VkResult real);  // applies the simulated fault, marks the Context lost
};

}  // namespace cogstereo
