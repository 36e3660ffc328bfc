// InstanceNorm2d: one workgroup per (n, 4-channel texel plane), a fixed-tree reduction in
// shared memory (shaders/instance_norm.comp). One dispatch: the statistics never leave the
// workgroup, so no scratch buffer and no second pass over memory from another dispatch.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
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
  const auto& attrs = std::get<InstanceNormAttrs>(node.attrs);

  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::instance_norm, node.name)
                             .spec({{"local_size_x", kLocalSize}, {"ACT", static_cast<int>(attrs.act.kind)}})
                             .push({{"planes", s.n * channels4(s)},
                                    {"plane", s.h * s.w},
                                    {"c4", channels4(s)},
                                    {"channels", s.c},
                                    {"eps", attrs.eps},
                                    {"alpha", attrs.act.alpha}})
                             .read(tensor(node.inputs[0]))
                             .write(tensor(node.output))
                             .foldedGroups(static_cast<uint64_t>(s.n * channels4(s)), *options.device)
                             .build());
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
