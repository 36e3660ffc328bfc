// Bounded waits for the device. A wait that never returns is worse than any error: a hung
// driver, or a device that a fault took away, would hang the caller with it. So every wait has
// a timeout, and VK_TIMEOUT and VK_ERROR_DEVICE_LOST become errors that say what happened and
// what to do. The Context is lost after either: work it queued may still be running (a hang)
// or be gone (a loss), and nothing submitted after it could be trusted. What the lost work used
// is destroyed only after settleIfLost(): a device that was slow rather than hung finishes
// first, and a hung one ends in its driver's reset (the desktop drivers reset a GPU that stops
// responding within seconds), after which Vulkan allows the destruction.
#include "vk/device_wait.hpp"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <string>

#include "cogstereo/error.hpp"
#include "vk/check.hpp"

namespace cogstereo {

namespace {
std::string secondsText(uint64_t ns) {
  char s[32];
  std::snprintf(s, sizeof s, "%g s", static_cast<double>(ns) * 1e-9);
  return s;
}
}  // namespace

VkResult Context::Impl::waitForFence(VkFence fence) {
  return afterWait(vkWaitForFences(device, 1, &fence, VK_TRUE, gpuTimeoutNs));
}

VkResult Context::Impl::waitForTimeline(VkSemaphore semaphore, uint64_t value) {
  VkSemaphoreWaitInfo wait{VK_STRUCTURE_TYPE_SEMAPHORE_WAIT_INFO};
  wait.semaphoreCount = 1;
  wait.pSemaphores = &semaphore;
  wait.pValues = &value;
  return afterWait(vkWaitSemaphores(device, &wait, gpuTimeoutNs));
}

VkResult Context::Impl::afterWait(VkResult real) {
  const int n = ++waits;
  const VkResult r = real == VK_SUCCESS && n == simulatedFault.atWait ? simulatedFault.result : real;
  if (r == VK_TIMEOUT || r == VK_ERROR_DEVICE_LOST) {
    std::lock_guard lock(lostMutex);
    if (!lost.exchange(true))
      lostBecause = r == VK_TIMEOUT ? "a wait ran past the GPU timeout of " + secondsText(gpuTimeoutNs)
                                    : std::string("a wait returned VK_ERROR_DEVICE_LOST");
  }
  return r;
}

void Context::Impl::checkWait(VkResult result, const std::string& what) const {
  if (result == VK_SUCCESS) return;
  const std::string device = "device '" + info.name + "'";
  const std::string after = ": this Context runs nothing more; make a new Context to go on";
  if (result == VK_TIMEOUT)
    throw Error(ErrorKind::DeviceLost,
                device + " did not finish " + what + " within the GPU timeout of " + secondsText(gpuTimeoutNs) +
                    " (ContextOptions::gpuTimeoutSeconds, COGSTEREO_GPU_TIMEOUT), so it may be hung" + after);
  if (result == VK_ERROR_DEVICE_LOST)
    throw Error(ErrorKind::DeviceLost, device + " was lost while running " + what +
                                           " (VK_ERROR_DEVICE_LOST: its driver gave it up after a fault or a hang)" +
                                           after);
  vk::check(result, ("waiting for " + what).c_str());
}

void Context::Impl::checkUsable() const {
  if (!lost) return;
  std::lock_guard lock(lostMutex);
  throw Error(ErrorKind::DeviceLost, "device '" + info.name + "' was lost earlier (" + lostBecause +
                                         "): this Context runs nothing more; make a new Context to go on");
}

void Context::Impl::settleIfLost() {
  if (!lost) return;
  std::lock_guard lock(queueMutex);  // vkDeviceWaitIdle synchronises with the queue
  vkDeviceWaitIdle(device);
}

namespace vk {

uint64_t gpuTimeoutNs(double requestedSeconds) {
  double seconds = requestedSeconds;
  std::string source = "ContextOptions::gpuTimeoutSeconds";
  if (seconds == 0) {
    const char* env = std::getenv("COGSTEREO_GPU_TIMEOUT");
    if (env && *env) {
      char* end = nullptr;
      seconds = std::strtod(env, &end);
      if (*end) seconds = -1;
      source = std::string("COGSTEREO_GPU_TIMEOUT '") + env + "'";
    } else {
      seconds = kDefaultGpuTimeoutSeconds;
    }
  }
  if (!(seconds > 0) || std::isnan(seconds))
    throw Error(ErrorKind::InvalidArgument, source + ": expected a positive number of seconds");
  // Beyond about 584 years the nanoseconds overflow: that is no timeout at all.
  return seconds >= 1.8e10 ? std::numeric_limits<uint64_t>::max() : static_cast<uint64_t>(seconds * 1e9);
}

Context::Impl::SimulatedFault simulatedFaultFromEnvironment() {
  const char* env = std::getenv("COGSTEREO_SIMULATE_GPU_FAULT");
  if (!env || !*env) return {};
  const std::string text = env;
  const size_t at = text.find('@');
  const std::string kind = text.substr(0, at);
  Context::Impl::SimulatedFault fault;
  fault.atWait = 1;
  if (at != std::string::npos) {
    char* end = nullptr;
    const long n = std::strtol(text.c_str() + at + 1, &end, 10);
    fault.atWait = *end || n < 1 || n > std::numeric_limits<int>::max() ? 0 : static_cast<int>(n);
  }
  fault.result = kind == "device-lost" ? VK_ERROR_DEVICE_LOST : kind == "timeout" ? VK_TIMEOUT : VK_SUCCESS;
  if (fault.result == VK_SUCCESS || fault.atWait == 0)
    throw Error(ErrorKind::InvalidArgument,
                "COGSTEREO_SIMULATE_GPU_FAULT '" + text + "': expected device-lost or timeout, optionally @N (N >= 1)");
  return fault;
}

}  // namespace vk
}  // namespace cogstereo
