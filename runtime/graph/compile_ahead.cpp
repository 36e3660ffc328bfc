#include "graph/compile_ahead.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <exception>
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "vk/allocator.hpp"
#include "vk/check.hpp"
#include "vk/device_info.hpp"
#include "vk/handles.hpp"
#include "vk/logical_device.hpp"
#include "vk/mesa_cache.hpp"

namespace cogstereo::graph {

namespace {

// Longer than a dispatch whose code the cache holds takes (about 1 ms on lavapipe): one that
// takes longer compiled, and the cache is cold. The helpers open then, so that a warm cache does
// not pay for devices and pipelines it does not need.
constexpr std::chrono::milliseconds kCompiledDispatch{10};

// A logical device that is waited for and destroyed last.
class OwnedDevice {
 public:
  explicit OwnedDevice(VkDevice device) : device_(device) {}
  OwnedDevice(const OwnedDevice&) = delete;
  OwnedDevice& operator=(const OwnedDevice&) = delete;
  ~OwnedDevice() {
    vkDeviceWaitIdle(device_);
    vkDestroyDevice(device_, nullptr);
  }
  VkDevice get() const { return device_; }

 private:
  VkDevice device_;
};

class HelperDevice {
 public:
  explicit HelperDevice(const Context::Impl& ctx)
      : timeoutNs_(ctx.gpuTimeoutNs),
        device_(vk::createLogicalDevice(ctx.physical, ctx.info, ctx.queueFamily)),
        allocator_(ctx.physical, device_.get(), ctx.info, 0),
        pipelines_(device_.get(), VK_NULL_HANDLE),
        commandPool_(vk::createCommandPool(device_.get(), ctx.queueFamily)),
        cmd_(device_.get(), commandPool_.get(), 1),
        fence_(vk::createFence(device_.get())) {
    vkGetDeviceQueue(device_.get(), ctx.queueFamily, 0, &queue_);
  }

  // Creates the pipeline here and dispatches it with no workgroups over mirrors of its bindings;
  // returns how long the dispatch took.
  double compile(const AheadDispatch& d) {
    const VkDevice device = device_.get();
    const vk::Pipeline& p = pipelines_.get(*d.pipeline);
    uint32_t texel = 0, storage = 0;
    std::vector<vk::SetBinding> bindings;
    for (const AheadBinding& b : d.bindings) {
      ++(b.binding.texelFormat != VK_FORMAT_UNDEFINED ? texel : storage);
      bindings.push_back({{mirror(b), b.binding.range.offset, b.binding.range.size}, b.binding.texelFormat});
    }
    std::vector<vk::BufferView> views;  // declared before the pool: its set names these views
    const vk::DescriptorPool pool = vk::createDescriptorPool(device, 1, texel, storage);
    const VkDescriptorSet set = vk::allocateDescriptorSet(device, pool.get(), p.setLayout);
    vk::writeDescriptorSet(device, set, bindings, views);

    const std::vector<uint32_t> push((p.desc.pushBytes + 3) / 4, 0u);
    const uint32_t none[3] = {0, 0, 0};
    vk::Recorder rec(cmd_[0]);
    rec.begin();
    rec.dispatch(p, set, push.data(), none, {}, {});
    rec.end();
    const auto start = std::chrono::steady_clock::now();
    submitAndWait();
    return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  }

 private:
  // This device's buffer of the same size as the graph device's buffer the binding is in.
  VkBuffer mirror(const AheadBinding& b) {
    const vk::BufferRange& r = b.binding.range;
    auto it = mirrors_.find(r.buffer);
    if (it == mirrors_.end()) {
      const VkDeviceSize bytes = b.blockBytes ? b.blockBytes : r.offset + r.size;
      const vk::Allocation a = allocator_.allocateBlock(bytes, vk::MemoryUsage::Device, "a warm-up mirror buffer");
      it = mirrors_.emplace(r.buffer, a.buffer).first;
    }
    return it->second;
  }

  void submitAndWait() {
    const VkFence fence = fence_.get();
    const VkCommandBuffer cmd = cmd_[0];
    VkSubmitInfo si{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    si.commandBufferCount = 1;
    si.pCommandBuffers = &cmd;
    VK_CHECK(vkQueueSubmit(queue_, 1, &si, fence));
    // The destructor's vkDeviceWaitIdle waits out a dispatch that ran past the timeout.
    vk::check(vkWaitForFences(device_.get(), 1, &fence, VK_TRUE, timeoutNs_), "vkWaitForFences (warm-up helper)");
    VK_CHECK(vkResetFences(device_.get(), 1, &fence));
    VK_CHECK(vkResetCommandBuffer(cmd, 0));
  }

  uint64_t timeoutNs_;
  // Declared in the order they depend on each other; destroyed in reverse.
  OwnedDevice device_;
  VkQueue queue_ = VK_NULL_HANDLE;
  vk::Allocator allocator_;
  vk::PipelineRegistry pipelines_;
  vk::CommandPool commandPool_;
  vk::CommandBuffers cmd_;
  vk::Fence fence_;
  std::map<VkBuffer, VkBuffer> mirrors_;  // the graph device's buffer -> this device's
};

}  // namespace

unsigned defaultAheadDevices(const DeviceInfo& device) {
  if (!vk::isLavapipe(device)) return 0;
  if (vk::mesaShaderCacheDisabled()) return 0;
  // With the graph's own device, one queue thread per host thread.
  return std::max(1u, std::thread::hardware_concurrency()) - 1;
}

AheadReport compileAhead(const Context::Impl& ctx, const std::vector<AheadDispatch>& dispatches, unsigned helpers,
                         const std::function<void(size_t)>& onGraphDevice) {
  AheadReport report;
  const size_t n = dispatches.size();
  report.dispatchMs.assign(n, 0.0);  // each index written by the one thread that took it
  std::atomic<size_t> next{0};
  std::atomic<unsigned> opened{0};
  std::mutex reportMutex;
  const auto help = [&] {
    std::vector<size_t> done;
    try {
      HelperDevice helper(ctx);
      ++opened;
      for (size_t i = next++; i < n; i = next++) {
        report.dispatchMs[i] = helper.compile(dispatches[i]);
        done.push_back(i);
      }
    } catch (const std::exception& e) {
      std::lock_guard lock(reportMutex);
      if (report.failure.empty()) report.failure = e.what();
    } catch (...) {
      std::lock_guard lock(reportMutex);
      if (report.failure.empty()) report.failure = "an unknown error";
    }
    std::lock_guard lock(reportMutex);
    report.byHelpers.insert(report.byHelpers.end(), done.begin(), done.end());
  };
  std::vector<std::thread> threads;
  const auto openHelpers = [&] {
    for (unsigned t = 0; t < std::min<size_t>(helpers, n); ++t) threads.emplace_back(help);
  };
  std::exception_ptr failure;
  try {
    if (!onGraphDevice) openHelpers();
    for (size_t i = onGraphDevice ? next++ : n; i < n; i = next++) {
      const auto start = std::chrono::steady_clock::now();
      onGraphDevice(i);
      const auto took = std::chrono::steady_clock::now() - start;
      report.dispatchMs[i] = std::chrono::duration<double, std::milli>(took).count();
      if (helpers && threads.empty() && took > kCompiledDispatch) openHelpers();
    }
  } catch (...) {
    failure = std::current_exception();
    next = n;
  }
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
  report.devices = opened;
  std::sort(report.byHelpers.begin(), report.byHelpers.end());
  return report;
}

}  // namespace cogstereo::graph
