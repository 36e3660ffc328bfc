// Concatenation along channels: buffer copies when the inputs fill whole texels, else one gather
// kernel over the output (shaders/concat.comp), so that a texel whose lanes come from two inputs
// (channel counts not multiples of 4) has one writer.
#include "cogstereo/error.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 128;
constexpr uint32_t kPerInvocation = 8;
}  // namespace

NodeKernels planConcat(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape out = graph.tensors()[node.output].shape;
  checkIndexRange(node.name, "output", packedTexels(out));
  const size_t count = node.inputs.size();
  if (count > Graph::kConcatMaxInputs)
    throw Error(ErrorKind::Unsupported, node.name + ": " + std::to_string(count) + " inputs; the kernel takes at most " +
                                            std::to_string(Graph::kConcatMaxInputs));

  // When every input but the last fills whole texels, each input's texels land unchanged in the
  // output (the last one's zero padding lanes become the output's): one buffer copy per input
  // and batch, several times faster than the gather kernel on lavapipe.
  bool texelAligned = true;
  for (size_t k = 0; k + 1 < count; ++k) texelAligned = texelAligned && graph.tensors()[node.inputs[k]].shape.c % 4 == 0;
  if (texelAligned) {
    NodeKernels k;
    const uint64_t plane = static_cast<uint64_t>(out.d * out.h * out.w) * 16;  // bytes of one channel texel plane
    uint64_t c4Offset = 0;
    for (const int id : node.inputs) {
      const uint64_t inC4 = static_cast<uint64_t>(channels4(graph.tensors()[id].shape));
      for (int64_t n = 0; n < out.n; ++n) {
        KernelDispatch d;
        d.copy = true;
        const uint64_t bytes = inC4 * plane;
        d.bindings = {{KernelBinding::Source::Tensor, id, false, static_cast<uint64_t>(n) * bytes, bytes},
                      {KernelBinding::Source::Tensor, node.output, true,
                       (static_cast<uint64_t>(n) * static_cast<uint64_t>(channels4(out)) + c4Offset) * plane, bytes}};
        k.dispatches.push_back(std::move(d));
      }
      c4Offset += inC4;
    }
    return k;
  }

  KernelDispatch d;
  d.pipeline.shader = "concat";
  d.pipeline.spec = {kLocalSize, kPerInvocation};
  // Unused input slots are bound to input 0 so the layout stays fixed; no channel maps to them.
  uint32_t offsets[Graph::kConcatMaxInputs + 1], inC4[Graph::kConcatMaxInputs];
  uint32_t offset = 0;
  for (size_t k = 0; k < Graph::kConcatMaxInputs; ++k) {
    const int id = node.inputs[k < count ? k : 0];
    const Shape s = graph.tensors()[id].shape;
    offsets[k] = offset;
    inC4[k] = static_cast<uint32_t>(channels4(s));
    if (k < count) offset += static_cast<uint32_t>(s.c);
    d.pipeline.bindings.push_back(vk::BindingType::TexelBuffer);
    d.bindings.push_back({KernelBinding::Source::Tensor, id, false});
  }
  offsets[Graph::kConcatMaxInputs] = offset;
  d.pipeline.bindings.push_back(vk::BindingType::StorageBuffer);
  d.bindings.push_back({KernelBinding::Source::Tensor, node.output, true});

  const int64_t total = packedTexels(out);
  foldGroups(ceilDiv(total, kLocalSize * kPerInvocation), *options.device, d.groups, node.name);
  d.push = {static_cast<uint32_t>(total), static_cast<uint32_t>(out.d * out.h * out.w), static_cast<uint32_t>(channels4(out)),
            0u /* std430 aligns the ivec4 that follows to 16 bytes */};
  d.push.insert(d.push.end(), offsets + 1, offsets + Graph::kConcatMaxInputs + 1);  // ends; input k starts at end k-1
  d.push.insert(d.push.end(), inC4, inC4 + Graph::kConcatMaxInputs);
  d.push.push_back(d.groups[0]);
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);

  NodeKernels k;
  k.dispatches.push_back(std::move(d));  // a copy: no FLOPs
  return k;
}

}  // namespace cogstereo::ops
