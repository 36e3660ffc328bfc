// InstanceNorm2d: one workgroup per (n, 4-channel texel plane), a fixed-tree reduction in
// shared memory (shaders/instance_norm.comp). One dispatch: the statistics never leave the
// workgroup, so no scratch buffer and no second pass over memory from another dispatch.
#include "cogstereo/error.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
// A multiple of lavapipe's 8 lanes; large enough that a 19,200-pixel plane is 300 texels per
// invocation, small enough that the 6-level tree's barriers stay cheap on lavapipe.
constexpr uint32_t kLocalSize = 64;
}  // namespace

NodeKernels planInstanceNorm(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape s = graph.tensors()[node.output].shape;
  checkIndexRange(node.name, "input", packedTexels(s));
  const auto& attrs = std::get<InstanceNormAttrs>(node.attrs);

  KernelDispatch d;
  d.pipeline.shader = "instance_norm";
  d.pipeline.spec = {kLocalSize, static_cast<uint32_t>(attrs.act.kind)};
  d.pipeline.bindings = {vk::BindingType::TexelBuffer, vk::BindingType::StorageBuffer};
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false},
                {KernelBinding::Source::Tensor, node.output, true}};
  foldGroups(static_cast<uint64_t>(s.n * channels4(s)), *options.device, d.groups, node.name);
  d.push = {static_cast<uint32_t>(s.n * channels4(s)), static_cast<uint32_t>(s.h * s.w),
            static_cast<uint32_t>(channels4(s)), static_cast<uint32_t>(s.c), bitsOf(attrs.eps), bitsOf(attrs.act.alpha),
            d.groups[0]};
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);

  NodeKernels k;
  k.dispatches.push_back(std::move(d));
  // Per element: 2 for the mean, 5 for the variance sums, 3 to normalise, 1 for the activation.
  k.flops = 11.0 * static_cast<double>(s.numel());
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::instanceNorm(TensorRef x, float eps, ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "instance_norm");
  const Shape xs = checked(x, n).shape;
  // PyTorch refuses it too: a single value has no spread to normalise by.
  if (xs.h * xs.w < 2)
    throw Error(ErrorKind::InvalidArgument, n + ": instance norm needs more than 1 spatial element, got " + xs.str());
  if (!(eps > 0.0f)) throw Error(ErrorKind::InvalidArgument, n + ": eps must be positive");
  return addNode(n, {x.id}, InstanceNormAttrs{eps, act}, xs);
}

}  // namespace cogstereo
