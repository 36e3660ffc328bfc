#include "graph/binding_limits.hpp"

#include <string>

#include "cogstereo/error.hpp"
#include "ops/layout.hpp"

namespace cogstereo::graph {

namespace {
void checkBinding(const std::string& node, const std::string& what, uint64_t bytes, vk::BindingType type,
                  const DeviceInfo& dev) {
  if (type == vk::BindingType::StorageBuffer && bytes > dev.maxStorageBufferRange)
    throw Error(ErrorKind::Unsupported, "node '" + node + "' writes " + what + " of " + std::to_string(bytes) +
                                            " bytes through one storage binding, but the device allows " +
                                            std::to_string(dev.maxStorageBufferRange) +
                                            " (maxStorageBufferRange); use a smaller input or split the tensor");
  if (type == vk::BindingType::TexelBuffer && bytes / 16 > dev.maxTexelBufferElements)
    throw Error(ErrorKind::Unsupported, "node '" + node + "' reads " + what + " of " + std::to_string(bytes / 16) +
                                            " texels through one texel buffer, but the device allows " +
                                            std::to_string(dev.maxTexelBufferElements) +
                                            " (maxTexelBufferElements); use a smaller input or split the tensor");
}
}  // namespace

void checkBindingLimits(const Graph& graph, const std::vector<ops::NodeKernels>& kernels, const ConstantPool& constants,
                        const DeviceInfo& device) {
  using Source = ops::KernelBinding::Source;
  const auto& tensors = graph.tensors();
  for (size_t i = 0; i < kernels.size(); ++i)
    for (const auto& d : kernels[i].dispatches) {
      if (d.copy) continue;  // a transfer, not a descriptor binding
      for (size_t b = 0; b < d.bindings.size(); ++b) {
        const ops::KernelBinding& kb = d.bindings[b];
        const int node = static_cast<int>(i);
        const uint64_t bytes = kb.byteSize ? kb.byteSize
                               : kb.source == Source::Tensor
                                   ? static_cast<uint64_t>(ops::packedBytes(tensors[kb.index].shape))
                               : kb.source == Source::Scratch ? kernels[i].scratchBytes[kb.index]
                                                              : constants.preparedBytes(node, kb.index);
        const std::string what = kb.source == Source::Tensor
                                     ? "tensor '" + tensors[kb.index].name + "' (" + tensors[kb.index].shape.str() + ")"
                                 : kb.source == Source::Scratch ? "its scratch memory"
                                                                : "its prepared weights";
        checkBinding(graph.nodes()[i].name, what, bytes, d.pipeline.bindings[b], device);
      }
    }
}

}  // namespace cogstereo::graph
