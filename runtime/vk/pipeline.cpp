#include "vk/pipeline.hpp"

#include <atomic>
#include <chrono>
#include <exception>
#include <set>
#include <thread>

#include "vk/check.hpp"
#include "vk/shader_registry.hpp"

namespace cogstereo::vk {

std::string PipelineDesc::key() const {
  std::string k = std::string(shaderName(shader)) + (reads == Reads::Storage ? ".storage|" : "|");
  for (uint32_t v : spec) k += std::to_string(v) + ",";
  k += "|";
  for (BindingType b : bindings) k += b == BindingType::TexelBuffer ? 't' : 's';
  return k + "|" + std::to_string(pushBytes);
}

PipelineRegistry::PipelineRegistry(VkDevice device, VkPipelineCache cache) : device_(device), cache_(cache) {}

void PipelineRegistry::destroy(const Pipeline& p) const {
  vkDestroyPipeline(device_, p.pipeline, nullptr);
  vkDestroyPipelineLayout(device_, p.layout, nullptr);
  vkDestroyDescriptorSetLayout(device_, p.setLayout, nullptr);
}

PipelineRegistry::~PipelineRegistry() {
  for (auto& [key, p] : pipelines_) destroy(*p);
  for (auto& [name, m] : modules_) vkDestroyShaderModule(device_, m, nullptr);
}

size_t PipelineRegistry::size() const {
  std::lock_guard lock(mutex_);
  return pipelines_.size();
}

const Pipeline& PipelineRegistry::get(const PipelineDesc& desc) {
  std::lock_guard lock(mutex_);
  const std::string key = desc.key();
  auto it = pipelines_.find(key);
  if (it != pipelines_.end()) return *it->second;
  auto p = create(desc);
  const Pipeline& ref = *p;
  pipelines_.emplace(key, std::move(p));
  return ref;
}

void PipelineRegistry::createAll(const std::vector<PipelineDesc>& descs, unsigned threads) {
  std::vector<const PipelineDesc*> missing;
  {
    std::lock_guard lock(mutex_);
    std::set<std::string> seen;
    for (const PipelineDesc& d : descs) {
      const std::string key = d.key();
      if (!pipelines_.count(key) && seen.insert(key).second) missing.push_back(&d);
    }
  }
  std::atomic<size_t> next{0};
  std::exception_ptr failure;
  std::mutex failureMutex;
  const auto work = [&] {
    while (true) {
      const size_t i = next++;
      if (i >= missing.size()) return;
      try {
        std::unique_ptr<Pipeline> p = create(*missing[i]);
        std::lock_guard lock(mutex_);
        // try_emplace leaves p alone when another thread's get() made the same pipeline first.
        if (!pipelines_.try_emplace(missing[i]->key(), std::move(p)).second) destroy(*p);
      } catch (...) {
        std::lock_guard lock(failureMutex);
        if (!failure) failure = std::current_exception();
        next = missing.size();
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < std::min<size_t>(std::max(1u, threads), missing.size()); ++t) pool.emplace_back(work);
  work();
  for (std::thread& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

VkShaderModule PipelineRegistry::module(Shader shader, Reads reads) {
  std::lock_guard lock(modulesMutex_);
  if (auto m = modules_.find({shader, reads}); m != modules_.end()) return m->second;
  const std::span<const uint32_t> words = shaderWords(shader, reads);
  VkShaderModuleCreateInfo smci{VK_STRUCTURE_TYPE_SHADER_MODULE_CREATE_INFO};
  smci.codeSize = words.size() * sizeof(uint32_t);
  smci.pCode = words.data();
  VkShaderModule module = VK_NULL_HANDLE;
  VK_CHECK(vkCreateShaderModule(device_, &smci, nullptr, &module));
  return modules_[{shader, reads}] = module;
}

std::unique_ptr<Pipeline> PipelineRegistry::create(const PipelineDesc& desc) {
  const VkShaderModule module = this->module(desc.shader, desc.reads);

  auto p = std::make_unique<Pipeline>();
  p->desc = desc;
  std::vector<VkDescriptorSetLayoutBinding> bindings(desc.bindings.size());
  for (size_t i = 0; i < bindings.size(); ++i) {
    bindings[i].binding = static_cast<uint32_t>(i);
    bindings[i].descriptorType = desc.bindings[i] == BindingType::TexelBuffer ? VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER
                                                                              : VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
    bindings[i].descriptorCount = 1;
    bindings[i].stageFlags = VK_SHADER_STAGE_COMPUTE_BIT;
  }
  VkDescriptorSetLayoutCreateInfo dlci{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_LAYOUT_CREATE_INFO};
  dlci.bindingCount = static_cast<uint32_t>(bindings.size());
  dlci.pBindings = bindings.data();
  VK_CHECK(vkCreateDescriptorSetLayout(device_, &dlci, nullptr, &p->setLayout));

  VkPushConstantRange range{VK_SHADER_STAGE_COMPUTE_BIT, 0, desc.pushBytes};
  VkPipelineLayoutCreateInfo plci{VK_STRUCTURE_TYPE_PIPELINE_LAYOUT_CREATE_INFO};
  plci.setLayoutCount = 1;
  plci.pSetLayouts = &p->setLayout;
  plci.pushConstantRangeCount = desc.pushBytes ? 1 : 0;
  plci.pPushConstantRanges = &range;
  if (VkResult r = vkCreatePipelineLayout(device_, &plci, nullptr, &p->layout); r != VK_SUCCESS) {
    vkDestroyDescriptorSetLayout(device_, p->setLayout, nullptr);
    check(r, "vkCreatePipelineLayout");
  }

  std::vector<VkSpecializationMapEntry> entries(desc.spec.size());
  for (size_t i = 0; i < entries.size(); ++i)
    entries[i] = {static_cast<uint32_t>(i), static_cast<uint32_t>(i * sizeof(uint32_t)), sizeof(uint32_t)};
  VkSpecializationInfo si{};
  si.mapEntryCount = static_cast<uint32_t>(entries.size());
  si.pMapEntries = entries.data();
  si.dataSize = desc.spec.size() * sizeof(uint32_t);
  si.pData = desc.spec.data();

  VkComputePipelineCreateInfo cpci{VK_STRUCTURE_TYPE_COMPUTE_PIPELINE_CREATE_INFO};
  cpci.stage = {VK_STRUCTURE_TYPE_PIPELINE_SHADER_STAGE_CREATE_INFO};
  cpci.stage.stage = VK_SHADER_STAGE_COMPUTE_BIT;
  cpci.stage.module = module;
  cpci.stage.pName = "main";
  cpci.stage.pSpecializationInfo = &si;
  cpci.layout = p->layout;
  const auto start = std::chrono::steady_clock::now();
  VkResult r = vkCreateComputePipelines(device_, cache_, 1, &cpci, nullptr, &p->pipeline);
  p->createMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  if (r != VK_SUCCESS) {
    vkDestroyPipelineLayout(device_, p->layout, nullptr);
    vkDestroyDescriptorSetLayout(device_, p->setLayout, nullptr);
    check(r, ("vkCreateComputePipelines(" + desc.key() + ")").c_str());
  }
  return p;
}

}  // namespace cogstereo::vk
