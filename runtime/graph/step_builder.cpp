#include "graph/step_builder.hpp"

#include <algorithm>

#include "vk/check.hpp"
#include "vk/pipeline.hpp"

namespace cogstereo::graph {

namespace {
// Room for every set the dispatches (copies need none) allocate; null when none does.
vk::DescriptorPool createPoolFor(VkDevice device, const std::vector<ops::NodeKernels>& kernels) {
  uint32_t sets = 0, texel = 0, storage = 0;
  for (const auto& k : kernels)
    for (const auto& d : k.dispatches) {
      if (d.copy) continue;
      ++sets;
      for (vk::BindingType t : d.pipeline.bindings) ++(t == vk::BindingType::TexelBuffer ? texel : storage);
    }
  if (!sets) return {};
  std::vector<VkDescriptorPoolSize> sizes;
  if (texel) sizes.push_back({VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER, texel});
  if (storage) sizes.push_back({VK_DESCRIPTOR_TYPE_STORAGE_BUFFER, storage});
  return vk::createDescriptorPool(device, sets, sizes);
}

class StepBuilder {
 public:
  StepBuilder(Context::Impl& ctx, const Graph& graph, const ConstantPool& constants, const DeviceMemory& memory,
              StepList& out)
      : ctx_(ctx), tensors_(graph.tensors()), constants_(constants), memory_(memory), out_(out) {}

  Step copy(int node, const ops::KernelDispatch& d) const {
    Step s;
    s.node = node;
    s.copy = true;
    s.reads = {rangeOf(node, d.bindings.at(0))};
    s.writes = {rangeOf(node, d.bindings.at(1))};
    return s;
  }

  Step dispatch(int node, const ops::KernelDispatch& d) {
    Step s;
    s.node = node;
    s.pipeline = &ctx_.pipelines->get(d.pipeline);
    out_.pipelines.insert(s.pipeline);
    s.push = d.push;
    std::copy(d.groups, d.groups + 3, s.groups);
    VkDescriptorSetAllocateInfo ai{VK_STRUCTURE_TYPE_DESCRIPTOR_SET_ALLOCATE_INFO};
    ai.descriptorPool = out_.descriptors.get();
    ai.descriptorSetCount = 1;
    ai.pSetLayouts = &s.pipeline->setLayout;
    VK_CHECK(vkAllocateDescriptorSets(ctx_.device, &ai, &s.set));
    const size_t n = d.bindings.size();
    std::vector<VkWriteDescriptorSet> writes(n);
    std::vector<VkDescriptorBufferInfo> bufferInfo(n);
    std::vector<VkBufferView> viewInfo(n);
    for (size_t b = 0; b < n; ++b) {
      const vk::BufferRange r = rangeOf(node, d.bindings[b]);
      (d.bindings[b].write ? s.writes : s.reads).push_back(r);
      writes[b] = {VK_STRUCTURE_TYPE_WRITE_DESCRIPTOR_SET};
      writes[b].dstSet = s.set;
      writes[b].dstBinding = static_cast<uint32_t>(b);
      writes[b].descriptorCount = 1;
      if (d.pipeline.bindings[b] == vk::BindingType::TexelBuffer) {
        out_.views.push_back(vk::createTexelView(ctx_.device, r));
        viewInfo[b] = out_.views.back().get();
        writes[b].descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_TEXEL_BUFFER;
        writes[b].pTexelBufferView = &viewInfo[b];
      } else {
        bufferInfo[b] = {r.buffer, r.offset, r.size};
        writes[b].descriptorType = VK_DESCRIPTOR_TYPE_STORAGE_BUFFER;
        writes[b].pBufferInfo = &bufferInfo[b];
      }
    }
    vkUpdateDescriptorSets(ctx_.device, static_cast<uint32_t>(n), writes.data(), 0, nullptr);
    return s;
  }

 private:
  // A binding's bytes: a graph constant's in the pool, other tensors' and scratch in device
  // memory; a binding with a byte size is that sub-range of its tensor.
  vk::BufferRange rangeOf(int node, const ops::KernelBinding& kb) const {
    using Source = ops::KernelBinding::Source;
    vk::BufferRange r = kb.source == Source::Prepared                     ? constants_.preparedRange(node, kb.index)
                        : kb.source == Source::Scratch                    ? memory_.scratchRange[node][kb.index]
                        : tensors_[kb.index].kind == TensorKind::Constant ? constants_.constantRange(kb.index)
                                                                          : memory_.tensorRange[kb.index];
    if (kb.byteSize) {
      r.offset += kb.byteOffset;
      r.size = kb.byteSize;
    }
    return r;
  }

  Context::Impl& ctx_;
  const std::vector<Graph::TensorInfo>& tensors_;
  const ConstantPool& constants_;
  const DeviceMemory& memory_;
  StepList& out_;
};
}  // namespace

StepList buildSteps(Context::Impl& ctx, const Graph& graph, const std::vector<ops::NodeKernels>& kernels,
                    const ConstantPool& constants, const DeviceMemory& memory) {
  StepList out;
  out.descriptors = createPoolFor(ctx.device, kernels);
  StepBuilder builder(ctx, graph, constants, memory, out);
  for (size_t i = 0; i < kernels.size(); ++i)
    for (const auto& d : kernels[i].dispatches) {
      const int node = static_cast<int>(i);
      out.steps.push_back(d.copy ? builder.copy(node, d) : builder.dispatch(node, d));
    }
  return out;
}

}  // namespace cogstereo::graph
