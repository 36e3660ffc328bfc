// Group-wise correlation volume (shaders/gwc_volume.comp). The volume is written once and
// read many times, so the kernel is shaped around the writes: one invocation per output texel
// column (n, 4 groups, y, x) and a run of disparities, holding its left features in registers.
#include <algorithm>

#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 64;
// Disparities per invocation: enough reuse of the left texels, and still 2 x 6 x 19,200
// invocations for IGEV's 8 groups x 48 disparities at 120x160.
constexpr int64_t kDisparitiesPerInvocation = 8;
}  // namespace

NodeKernels planGwcVolume(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const auto& attrs = std::get<GwcVolumeAttrs>(node.attrs);
  const Shape in = graph.tensors()[node.inputs[0]].shape;
  const Shape out = graph.tensors()[node.output].shape;
  checkIndexRange(node.name, "input", packedTexels(in));
  checkIndexRange(node.name, "output volume", packedTexels(out));
  const int64_t perGroup = in.c / attrs.groups;
  const int64_t chunks = ceilDiv(attrs.disparities, kDisparitiesPerInvocation);
  const int64_t invocations = out.n * channels4(out) * chunks * out.h * out.w;
  checkIndexRange(node.name, "invocation grid", invocations);

  KernelDispatch d;
  d.pipeline.shader = "gwc_volume";
  d.pipeline.spec = {kLocalSize, static_cast<uint32_t>(perGroup), static_cast<uint32_t>(kDisparitiesPerInvocation)};
  d.pipeline.bindings = {vk::BindingType::TexelBuffer, vk::BindingType::TexelBuffer, vk::BindingType::StorageBuffer};
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false},
                {KernelBinding::Source::Tensor, node.inputs[1], false},
                {KernelBinding::Source::Tensor, node.output, true}};
  foldGroups(ceilDiv(invocations, kLocalSize), *options.device, d.groups, node.name);
  d.push = {static_cast<uint32_t>(invocations), static_cast<uint32_t>(in.w),           static_cast<uint32_t>(in.h),
            static_cast<uint32_t>(attrs.disparities), static_cast<uint32_t>(chunks),   static_cast<uint32_t>(channels4(out)),
            static_cast<uint32_t>(channels4(in)),     d.groups[0]};
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);

  NodeKernels k;
  k.dispatches.push_back(std::move(d));
  // A multiply and an add per channel and output element, then the divide.
  k.flops = static_cast<double>(out.numel()) * (2.0 * static_cast<double>(perGroup) + 1.0);
  return k;
}

}  // namespace cogstereo::ops
