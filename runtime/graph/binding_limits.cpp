#include "graph/binding_limits.hpp"

#include <string>

#include "cogstereo/error.hpp"
#include "ops/layout.hpp"
#include "vk/shader_interface.hpp"
#include "vk/shader_registry.hpp"

namespace cogstereo::graph {

namespace {

using Source = ops::KernelBinding::Source;

// A binding's extent as stored: bytes, and texels of 16 (fp32) or 8 (fp16) bytes.
struct BindingSize {
  uint64_t bytes = 0, texels = 0;
};

BindingSize bindingSize(const Graph& graph, const std::vector<ops::NodeKernels>& kernels, size_t node,
                        const ops::KernelBinding& kb, const ConstantPool& constants, const PrecisionPlan& precision) {
  const uint64_t texelBytes = precision.halfBinding(graph, constants, static_cast<int>(node), kb) ? 8 : 16;
  uint64_t bytes = 0;
  if (kb.byteSize)
    bytes = kb.byteSize;  // a kernel binds byte ranges of fp32 tensors only
  else if (kb.source == Source::Prepared)
    bytes = constants.preparedBytes(static_cast<int>(node), kb.index);
  else if (kb.source == Source::Scratch)
    bytes = kernels[node].scratchBytes[kb.index];
  else
    bytes = static_cast<uint64_t>(ops::packedTexels(graph.tensors()[kb.index].shape)) * texelBytes;
  return {bytes, bytes / texelBytes};
}

std::string bindingName(const Graph& graph, const ops::KernelBinding& kb) {
  const auto& tensors = graph.tensors();
  if (kb.source == Source::Tensor)
    return "tensor '" + tensors[kb.index].name + "' (" + tensors[kb.index].shape.str() + ")";
  return kb.source == Source::Scratch ? "its scratch memory" : "its prepared weights";
}

void checkBinding(const std::string& node, const std::string& what, bool write, BindingSize size, vk::BindingType type,
                  const DeviceInfo& dev) {
  const uint64_t bytes = size.bytes;
  if (type == vk::BindingType::StorageBuffer && bytes > dev.maxStorageBufferRange)
    throw Error(ErrorKind::Unsupported, "node '" + node + (write ? "' writes " : "' reads ") + what + " of " +
                                            std::to_string(bytes) +
                                            " bytes through one storage binding, but the device allows " +
                                            std::to_string(dev.maxStorageBufferRange) +
                                            " (maxStorageBufferRange); use a smaller input or split the tensor");
  if (type == vk::BindingType::TexelBuffer && size.texels > dev.maxTexelBufferElements)
    throw Error(ErrorKind::Unsupported, "node '" + node + "' reads " + what + " of " + std::to_string(size.texels) +
                                            " texels through one texel buffer, but the device allows " +
                                            std::to_string(dev.maxTexelBufferElements) +
                                            " (maxTexelBufferElements); use a smaller input or split the tensor");
}

bool anyTexelBindingTooLarge(const Graph& graph, const std::vector<ops::NodeKernels>& kernels, size_t node,
                             const ops::KernelDispatch& d, const ConstantPool& constants,
                             const PrecisionPlan& precision, const DeviceInfo& device) {
  for (size_t b = 0; b < d.bindings.size(); ++b)
    if (d.pipeline.bindings[b] == vk::BindingType::TexelBuffer &&
        bindingSize(graph, kernels, node, d.bindings[b], constants, precision).texels > device.maxTexelBufferElements)
      return true;
  return false;
}

}  // namespace

void chooseTensorReads(const Graph& graph, std::vector<ops::NodeKernels>& kernels, const ConstantPool& constants,
                       const PrecisionPlan& precision, const DeviceInfo& device, TensorReads policy) {
  if (policy == TensorReads::TexelBuffers) return;
  for (size_t i = 0; i < kernels.size(); ++i)
    for (auto& d : kernels[i].dispatches) {
      if (d.copy) continue;
      if (policy == TensorReads::Auto && !anyTexelBindingTooLarge(graph, kernels, i, d, constants, precision, device))
        continue;
      d.pipeline.reads = vk::Reads::Storage;
      d.pipeline.bindings = vk::shaderInterface(d.pipeline.shader, vk::Reads::Storage).bindings;
    }
}

// A dispatch's workgroup, from the shader's local_size_x/y/z specialization constants (every
// shader declares its size that way): within the device's per-axis and total limits.
void checkWorkgroup(const std::string& node, const ops::KernelDispatch& d, const DeviceInfo& device) {
  uint32_t size[3] = {1, 1, 1};
  for (const auto& s : vk::shaderInterface(d.pipeline.shader, d.pipeline.reads).spec)
    if (s.name.rfind("local_size_", 0) == 0) size[s.name.back() - 'x'] = d.pipeline.spec[s.id];
  const uint64_t invocations = uint64_t{size[0]} * size[1] * size[2];
  const bool axesFit = size[0] <= device.maxComputeWorkGroupSize[0] && size[1] <= device.maxComputeWorkGroupSize[1] &&
                       size[2] <= device.maxComputeWorkGroupSize[2];
  if (invocations > device.maxComputeWorkGroupInvocations || !axesFit)
    throw Error(ErrorKind::Unsupported,
                "node '" + node + "': shader '" + std::string(vk::shaderName(d.pipeline.shader)) +
                    "' runs workgroups of " + std::to_string(size[0]) + "x" + std::to_string(size[1]) + "x" +
                    std::to_string(size[2]) + " invocations, but the device allows " +
                    std::to_string(device.maxComputeWorkGroupInvocations) + " (maxComputeWorkGroupInvocations) and " +
                    std::to_string(device.maxComputeWorkGroupSize[0]) + "x" +
                    std::to_string(device.maxComputeWorkGroupSize[1]) + "x" +
                    std::to_string(device.maxComputeWorkGroupSize[2]) + " (maxComputeWorkGroupSize)");
}

void checkBindingLimits(const Graph& graph, const std::vector<ops::NodeKernels>& kernels, const ConstantPool& constants,
                        const PrecisionPlan& precision, const DeviceInfo& device) {
  for (size_t i = 0; i < kernels.size(); ++i)
    for (const auto& d : kernels[i].dispatches) {
      if (d.copy) continue;  // a transfer, not a descriptor binding
      checkWorkgroup(graph.nodes()[i].name, d, device);
      for (size_t b = 0; b < d.bindings.size(); ++b)
        checkBinding(graph.nodes()[i].name, bindingName(graph, d.bindings[b]), d.bindings[b].write,
                     bindingSize(graph, kernels, i, d.bindings[b], constants, precision), d.pipeline.bindings[b],
                     device);
    }
}

}  // namespace cogstereo::graph
