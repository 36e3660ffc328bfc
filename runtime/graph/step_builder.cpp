#include "graph/step_builder.hpp"

#include <algorithm>

#include "cogstereo/error.hpp"
#include "vk/allocator.hpp"
#include "vk/pipeline.hpp"
#include "vk/shader_registry.hpp"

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
  return vk::createDescriptorPool(device, sets, texel, storage);
}

class StepBuilder {
 public:
  StepBuilder(Context::Impl& ctx, const Graph& graph, const ConstantPool& constants, const PrecisionPlan& precision,
              const DeviceMemory& memory, const DeviceInfo& device, StepList& out)
      : ctx_(ctx),
        graph_(graph),
        constants_(constants),
        precision_(precision),
        memory_(memory),
        alignment_(device.offsetAlignment()),
        out_(out) {}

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
    AheadDispatch* first = nullptr;  // set when this is the pipeline's first dispatch
    if (out_.pipelines.insert(s.pipeline).second)
      first = &out_.firstDispatches.emplace_back(AheadDispatch{out_.steps.size(), &s.pipeline->desc, {}});
    s.push = d.push;
    std::copy(d.groups, d.groups + 3, s.groups);
    s.set = vk::allocateDescriptorSet(ctx_.device, out_.descriptors.get(), s.pipeline->setLayout);
    std::vector<vk::SetBinding> bindings;
    for (size_t b = 0; b < d.bindings.size(); ++b) {
      const vk::BufferRange r = rangeOf(node, d.bindings[b]);
      checkAlignment(node, d, b, r);
      (d.bindings[b].write ? s.writes : s.reads).push_back(r);
      const bool texel = d.pipeline.bindings[b] == vk::BindingType::TexelBuffer;
      const bool half = texel && precision_.halfBinding(graph_, constants_, node, d.bindings[b]);
      bindings.push_back({r, texel ? vk::texelFormat(half) : VK_FORMAT_UNDEFINED});
      if (first) first->bindings.push_back({bindings.back(), ctx_.allocator->blockBytes(r.buffer)});
    }
    vk::writeDescriptorSet(ctx_.device, s.set, bindings, out_.views);
    return s;
  }

 private:
  // The offsets the memory plan gives are multiples of the alignment; a kernel's sub-range
  // (KernelBinding::byteOffset) must keep them so.
  void checkAlignment(int node, const ops::KernelDispatch& d, size_t binding, const vk::BufferRange& r) const {
    if (r.offset % alignment_ == 0) return;
    throw Error(ErrorKind::Unsupported,
                "node '" + graph_.nodes()[node].name + "' binds binding " + std::to_string(binding) + " of " +
                    std::string(vk::shaderName(d.pipeline.shader)) + " at byte " +
                    std::to_string(d.bindings[binding].byteOffset) + " of its tensor, not a multiple of the " +
                    std::to_string(alignment_) + "-byte offset alignment the device requires");
  }

  // A binding's bytes: a graph constant's in the pool, other tensors' and scratch in device
  // memory; a binding with a byte size is that sub-range of its tensor.
  vk::BufferRange rangeOf(int node, const ops::KernelBinding& kb) const {
    using Source = ops::KernelBinding::Source;
    vk::BufferRange r = kb.source == Source::Prepared  ? constants_.preparedRange(node, kb.index)
                        : kb.source == Source::Scratch ? memory_.scratchRange[node][kb.index]
                        : graph_.tensors()[kb.index].kind == TensorKind::Constant ? constants_.constantRange(kb.index)
                                                                                  : memory_.tensorRange[kb.index];
    if (kb.byteSize) {
      r.offset += kb.byteOffset;
      r.size = kb.byteSize;
    }
    return r;
  }

  Context::Impl& ctx_;
  const Graph& graph_;
  const ConstantPool& constants_;
  const PrecisionPlan& precision_;
  const DeviceMemory& memory_;
  const VkDeviceSize alignment_;
  StepList& out_;
};
}  // namespace

StepList buildSteps(Context::Impl& ctx, const Graph& graph, const std::vector<ops::NodeKernels>& kernels,
                    const ConstantPool& constants, const PrecisionPlan& precision, const DeviceMemory& memory,
                    const DeviceInfo& device) {
  StepList out;
  out.descriptors = createPoolFor(ctx.device, kernels);
  StepBuilder builder(ctx, graph, constants, precision, memory, device, out);
  for (size_t i = 0; i < kernels.size(); ++i)
    for (const auto& d : kernels[i].dispatches) {
      const int node = static_cast<int>(i);
      out.steps.push_back(d.copy ? builder.copy(node, d) : builder.dispatch(node, d));
    }
  return out;
}

}  // namespace cogstereo::graph
