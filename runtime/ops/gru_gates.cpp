// The elementwise gates of IGEV's ConvGRU (shaders/gru_gates.comp): r * h before conv_q, and
// the update ((1 - z) * h) + (z * q) after it. One pass over h; z and r are read from the one
// tensor the fused z/r convolution writes.
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 128;
constexpr uint32_t kPerInvocation = 8;
}  // namespace

NodeKernels planGruGate(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const bool update = node.op == OpKind::GruUpdate;
  const int zrId = node.inputs[update ? 1 : 0];
  const int hId = node.inputs[update ? 0 : 1];
  const int qId = update ? node.inputs[2] : hId;  // the reset gate binds h in q's slot: a fixed layout
  const Shape h = graph.tensors()[hId].shape;
  checkIndexRange(node.name, "zr", packedTexels(graph.tensors()[zrId].shape));

  KernelDispatch d;
  d.pipeline.shader = "gru_gates";
  d.pipeline.spec = {kLocalSize, kPerInvocation, update, h.c % 4 == 0};
  d.pipeline.bindings = {vk::BindingType::TexelBuffer, vk::BindingType::TexelBuffer, vk::BindingType::TexelBuffer,
                         vk::BindingType::StorageBuffer};
  d.bindings = {{KernelBinding::Source::Tensor, zrId, false},
                {KernelBinding::Source::Tensor, hId, false},
                {KernelBinding::Source::Tensor, qId, false},
                {KernelBinding::Source::Tensor, node.output, true}};
  const int64_t total = packedTexels(h);
  foldGroups(ceilDiv(total, kLocalSize * kPerInvocation), *options.device, d.groups, node.name);
  d.push = {static_cast<uint32_t>(total), static_cast<uint32_t>(h.h * h.w), static_cast<uint32_t>(channels4(h)),
            static_cast<uint32_t>(h.c), d.groups[0]};
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);

  NodeKernels k;
  k.dispatches.push_back(std::move(d));
  k.flops = static_cast<double>(h.numel()) * (update ? 4.0 : 1.0);
  return k;
}

}  // namespace cogstereo::ops
