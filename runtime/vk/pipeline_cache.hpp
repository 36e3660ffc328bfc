#pragma once
// A VkPipelineCache saved to disk between runs. The file starts with a header keyed on the
// device, the driver and our version; any mismatch or damage is treated as a miss.
#include <vulkan/vulkan.h>

#include <string>

#include "cogstereo/context.hpp"

namespace cogstereo::vk {

class PersistentPipelineCache {
 public:
  // dir: as ContextOptions::pipelineCacheDir ("" = default location, "none" = in memory only).
  PersistentPipelineCache(VkDevice device, const DeviceInfo& info, const std::string& dir);
  ~PersistentPipelineCache();
  PersistentPipelineCache(const PersistentPipelineCache&) = delete;
  PersistentPipelineCache& operator=(const PersistentPipelineCache&) = delete;

  VkPipelineCache handle() const { return cache_; }
  const std::string& path() const { return path_; }  // empty when disabled
  bool loadedFromDisk() const { return loaded_; }
  void save();

 private:
  VkDevice device_;
  DeviceInfo info_;
  std::string path_;
  VkPipelineCache cache_ = VK_NULL_HANDLE;
  bool loaded_ = false;
};

// The header bytes for a device, exposed for tests of the keying.
std::string pipelineCacheHeader(const DeviceInfo& info, uint64_t dataBytes, uint64_t checksum);

}  // namespace cogstereo::vk
