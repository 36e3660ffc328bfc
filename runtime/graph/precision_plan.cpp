#include "graph/precision_plan.hpp"

#include "cogstereo/error.hpp"
#include "ops/layout.hpp"
#include "vk/shader_interface.hpp"
#include "vk/shader_registry.hpp"

namespace cogstereo::graph {

namespace {
using Source = ops::KernelBinding::Source;

// Buffers by one index: graph tensors first (constants among them unused), then pool blobs,
// then every node's scratch buffers.
class Buffers {
 public:
  Buffers(const Graph& graph, const ConstantPool& constants, const std::vector<ops::NodeKernels>& kernels)
      : graph_(graph), constants_(constants), tensors_(graph.tensors().size()) {
    size_t next = tensors_ + constants.blobCount();
    for (const ops::NodeKernels& k : kernels) {
      firstScratch_.push_back(next);
      next += k.scratchBytes.size();
    }
    count_ = next;
  }

  size_t of(int node, const ops::KernelBinding& b) const {
    if (const auto blob = constants_.blobOf(graph_, node, b)) return tensors_ + *blob;
    if (b.source == Source::Scratch) return scratch(node, b.index);
    return static_cast<size_t>(b.index);
  }
  size_t scratch(int node, int index) const { return firstScratch_[node] + static_cast<size_t>(index); }
  size_t count() const { return count_; }

 private:
  const Graph& graph_;
  const ConstantPool& constants_;
  size_t tensors_, count_ = 0;
  std::vector<size_t> firstScratch_;  // per node
};
}  // namespace

bool PrecisionPlan::halfBinding(const Graph& graph, const ConstantPool& constants, int node,
                                const ops::KernelBinding& b) const {
  if (const auto blob = constants.blobOf(graph, node, b)) return constants.half(*blob);
  if (b.source == Source::Scratch) return halfScratch[node][b.index];
  return halfTensor[b.index];
}

uint64_t PrecisionPlan::tensorBytes(const Graph& graph, int tensor) const {
  return static_cast<uint64_t>(ops::packedTexels(graph.tensors()[tensor].shape)) * (halfTensor[tensor] ? 8 : 16);
}

PrecisionPlan planPrecision(const Graph& graph, std::vector<ops::NodeKernels>& kernels, ConstantPool& constants,
                            Precision precision, const DeviceInfo& device) {
  const auto& tensors = graph.tensors();
  PrecisionPlan plan;
  plan.halfTensor.assign(tensors.size(), false);
  plan.halfScratch.resize(kernels.size());
  for (size_t node = 0; node < kernels.size(); ++node)
    plan.halfScratch[node].assign(kernels[node].scratchBytes.size(), false);
  if (precision == Precision::FP32) return plan;
  if (!device.rgba16fUniformTexelBuffer)
    throw Error(ErrorKind::Unsupported, "device '" + device.name +
                                            "' cannot read R16G16B16A16_SFLOAT uniform texel buffers, which fp16 "
                                            "tensors need; use precision fp32");

  const Buffers buffers(graph, constants, kernels);
  std::vector<bool> half(buffers.count(), true);
  for (size_t t = 0; t < tensors.size(); ++t)
    if (tensors[t].kind == TensorKind::Input || tensors[t].keepFp32) half[t] = false;
  for (const auto& [name, id] : graph.outputs()) half[id] = false;
  for (size_t blob = 0; blob < constants.blobCount(); ++blob)
    if (constants.keepsFp32(blob)) half[tensors.size() + blob] = false;
  for (const auto& [id, value] : graph.constants())
    if (tensors[id].keepFp32)
      for (size_t node = 0; node < kernels.size(); ++node)
        for (const auto& d : kernels[node].dispatches)
          for (const auto& b : d.bindings)
            if (b.source == Source::Tensor && b.index == id) half[buffers.of(static_cast<int>(node), b)] = false;

  std::vector<std::pair<size_t, size_t>> copies;  // buffers a copy ties together
  for (size_t node = 0; node < kernels.size(); ++node)
    for (const auto& d : kernels[node].dispatches) {
      const int n = static_cast<int>(node);
      if (d.copy) {
        copies.emplace_back(buffers.of(n, d.bindings[0]), buffers.of(n, d.bindings[1]));
        continue;
      }
      const std::vector<bool>& capable = vk::shaderInterface(d.pipeline.shader).halfCapable;
      for (size_t b = 0; b < d.bindings.size(); ++b) {
        if (!capable[b] || d.bindings[b].byteSize) half[buffers.of(n, d.bindings[b])] = false;
      }
    }
  for (bool changed = true; changed;) {  // an fp32 buffer makes every buffer copied to or from it fp32
    changed = false;
    for (const auto& [from, to] : copies)
      if (half[from] != half[to]) {
        half[from] = half[to] = false;
        changed = true;
      }
  }

  for (size_t t = 0; t < tensors.size(); ++t)
    if (tensors[t].kind != TensorKind::Constant) plan.halfTensor[t] = half[t];
  for (size_t blob = 0; blob < constants.blobCount(); ++blob)
    if (half[tensors.size() + blob]) constants.setHalf(blob);
  for (size_t node = 0; node < kernels.size(); ++node) {
    std::vector<uint64_t>& bytes = kernels[node].scratchBytes;
    for (size_t i = 0; i < bytes.size(); ++i)
      if (half[buffers.scratch(static_cast<int>(node), static_cast<int>(i))]) {
        plan.halfScratch[node][i] = true;
        bytes[i] /= 2;  // sized by the op in fp32 texels
      }
  }
  for (size_t node = 0; node < kernels.size(); ++node)
    for (auto& d : kernels[node].dispatches)
      for (size_t b = 0; b < d.bindings.size(); ++b) {
        ops::KernelBinding& kb = d.bindings[b];
        if (!plan.halfBinding(graph, constants, static_cast<int>(node), kb)) continue;
        if (kb.source == Source::Tensor && tensors[kb.index].kind == TensorKind::Constant)
          plan.halfTensor[kb.index] = true;
        if (d.copy) {
          kb.byteOffset /= 2;
          kb.byteSize /= 2;
        } else {
          d.pipeline.spec.at(vk::kHalfSpecBase + b) = 1;
        }
      }
  return plan;
}

bool fp16Arithmetic(const CompileOptions& options, const DeviceInfo& device) {
  const bool built = vk::shaderBuilt(vk::Shader::conv_gemm_f16);
  if (!options.fp16Arithmetic)
    return options.precision == Precision::FP16 && device.shaderFloat16 && built && !device.isCpu();
  if (!*options.fp16Arithmetic) return false;
  if (options.precision != Precision::FP16)
    throw Error(ErrorKind::InvalidArgument, "fp16 arithmetic computes on fp16 storage: it needs precision fp16, not " +
                                                std::string(precisionName(options.precision)));
  if (!device.shaderFloat16)
    throw Error(ErrorKind::Unsupported,
                "fp16 arithmetic needs the shaderFloat16 feature, which " + device.name + " does not offer");
  if (!built)
    throw Error(ErrorKind::Unsupported, "this build's glslang could not compile the fp16 twins (conv_gemm_f16)");
  return true;
}

}  // namespace cogstereo::graph
