#include "vk/pipeline_cache.hpp"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <vector>

#include "vk/check.hpp"

namespace cogstereo::vk {

namespace {

constexpr char kMagic[8] = {'C', 'S', 'V', 'K', 'P', 'C', '0', '1'};

uint64_t fnv1a(const char* data, size_t n) {
  uint64_t h = 1469598103934665603ull;
  for (size_t i = 0; i < n; ++i) h = (h ^ static_cast<unsigned char>(data[i])) * 1099511628211ull;
  return h;
}

std::string defaultDir() {
  if (const char* d = std::getenv("COGSTEREO_CACHE_DIR"); d && *d) return d;
  if (const char* x = std::getenv("XDG_CACHE_HOME"); x && *x) return std::string(x) + "/cogstereo";
  if (const char* h = std::getenv("HOME"); h && *h) return std::string(h) + "/.cache/cogstereo";
  return "none";
}

template <typename T>
void put(std::string& s, const T& v) {
  s.append(reinterpret_cast<const char*>(&v), sizeof(v));
}

}  // namespace

std::string pipelineCacheHeader(const DeviceInfo& info, uint64_t dataBytes, uint64_t checksum) {
  std::string h(kMagic, sizeof(kMagic));
  put(h, info.vendorId);
  put(h, info.deviceId);
  put(h, info.driverId);
  put(h, info.driverVersion);
  h.append(reinterpret_cast<const char*>(info.pipelineCacheUuid), sizeof(info.pipelineCacheUuid));
  char version[16] = {};
  std::strncpy(version, COGSTEREO_VERSION, sizeof(version) - 1);
  h.append(version, sizeof(version));
  put(h, static_cast<uint32_t>(sizeof(void*)));  // pointer size and byte order of this build
  put(h, static_cast<uint32_t>(0x01020304));
  put(h, dataBytes);
  put(h, checksum);
  return h;
}

PersistentPipelineCache::PersistentPipelineCache(VkDevice device, const DeviceInfo& info, const std::string& dir)
    : device_(device), info_(info) {
  const std::string d = dir.empty() ? defaultDir() : dir;
  std::vector<char> initial;
  if (d != "none") {
    path_ = d + "/pipelines-" + std::to_string(info.vendorId) + "-" + std::to_string(info.deviceId) + ".bin";
    std::ifstream in(path_, std::ios::binary);
    if (in) {
      std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const size_t headerBytes = pipelineCacheHeader(info, 0, 0).size();
      if (file.size() >= headerBytes) {
        const std::string data = file.substr(headerBytes);
        if (file.compare(0, headerBytes, pipelineCacheHeader(info, data.size(), fnv1a(data.data(), data.size()))) ==
            0) {
          initial.assign(data.begin(), data.end());
          loaded_ = true;
        }
      }
    }
  }
  VkPipelineCacheCreateInfo ci{VK_STRUCTURE_TYPE_PIPELINE_CACHE_CREATE_INFO};
  ci.initialDataSize = initial.size();
  ci.pInitialData = initial.empty() ? nullptr : initial.data();
  if (vkCreatePipelineCache(device_, &ci, nullptr, &cache_) != VK_SUCCESS) {
    // The driver rejected the blob despite our header: start empty rather than fail.
    ci.initialDataSize = 0;
    ci.pInitialData = nullptr;
    loaded_ = false;
    VK_CHECK(vkCreatePipelineCache(device_, &ci, nullptr, &cache_));
  }
}

PersistentPipelineCache::~PersistentPipelineCache() {
  if (cache_) vkDestroyPipelineCache(device_, cache_, nullptr);
}

void PersistentPipelineCache::save() {
  if (path_.empty() || !cache_) return;
  size_t size = 0;
  if (vkGetPipelineCacheData(device_, cache_, &size, nullptr) != VK_SUCCESS) return;
  std::vector<char> data(size);
  if (vkGetPipelineCacheData(device_, cache_, &size, data.data()) != VK_SUCCESS) return;
  data.resize(size);
  // A cache that cannot be written only costs start-up time next run: warn, do not fail.
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path_).parent_path(), ec);
  const std::string tmp =
      path_ + ".tmp" + std::to_string(::getpid()) + "-" + std::to_string(reinterpret_cast<uintptr_t>(this));
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {
      std::fprintf(stderr, "cogstereo: cannot write pipeline cache %s\n", tmp.c_str());
      return;
    }
    const std::string header = pipelineCacheHeader(info_, data.size(), fnv1a(data.data(), data.size()));
    out.write(header.data(), static_cast<std::streamsize>(header.size()));
    out.write(data.data(), static_cast<std::streamsize>(data.size()));
  }
  std::filesystem::rename(tmp, path_, ec);  // atomic: a concurrent reader sees old or new, never half
  if (ec) std::filesystem::remove(tmp, ec);
}

}  // namespace cogstereo::vk
