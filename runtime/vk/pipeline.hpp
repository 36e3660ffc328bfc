#pragma once
// Compute pipelines built from the embedded SPIR-V: one per (shader, specialization constants),
// created once and shared by every node that needs it.
#include <vulkan/vulkan.h>

#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "shader_ids.hpp"
#include "vk/shader_registry.hpp"

namespace cogstereo::vk {

enum class BindingType { TexelBuffer, StorageBuffer };

struct PipelineDesc {
  Shader shader{};
  Reads reads = Reads::Texel;         // which variant of the shader
  std::vector<uint32_t> spec;         // specialization constants 0..n-1, 32 bits each (bools as 0/1)
  std::vector<BindingType> bindings;  // the shader's own, reflected (ops/dispatch_builder.hpp)
  uint32_t pushBytes = 0;

  std::string key() const;
};

struct Pipeline {
  PipelineDesc desc;
  VkDescriptorSetLayout setLayout = VK_NULL_HANDLE;
  VkPipelineLayout layout = VK_NULL_HANDLE;
  VkPipeline pipeline = VK_NULL_HANDLE;
  double createMs = 0.0;  // what vkCreateComputePipelines took (lavapipe: SPIR-V to NIR, NIR's passes)
};

class PipelineRegistry {
 public:
  PipelineRegistry(VkDevice device, VkPipelineCache cache);
  ~PipelineRegistry();
  PipelineRegistry(const PipelineRegistry&) = delete;
  PipelineRegistry& operator=(const PipelineRegistry&) = delete;

  const Pipeline& get(const PipelineDesc& desc);
  // Creates those of `descs` not made yet on up to `threads` threads: drivers compile a pipeline
  // on the thread that creates it (lavapipe runs LLVM there), and a pipeline cache is internally
  // synchronized, so they compile side by side. get() then finds them.
  void createAll(const std::vector<PipelineDesc>& descs, unsigned threads);
  size_t size() const;

 private:
  std::unique_ptr<Pipeline> create(const PipelineDesc& desc);
  VkShaderModule module(Shader shader, Reads reads);  // made once per shader and read path
  void destroy(const Pipeline& p) const;

  VkDevice device_;
  VkPipelineCache cache_;
  std::map<std::pair<Shader, Reads>, VkShaderModule> modules_;  // guarded by modulesMutex_
  std::map<std::string, std::unique_ptr<Pipeline>> pipelines_;  // guarded by mutex_
  mutable std::mutex mutex_, modulesMutex_;
};

}  // namespace cogstereo::vk
