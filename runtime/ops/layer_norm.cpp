// LayerNorm over channels: one invocation per (n, y, x) position (shaders/layer_norm.comp).
// gamma and beta are bound as the graph's constants, packed NC4HW4 like any tensor.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 64;
}

NodeKernels planLayerNorm(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape s = graph.tensors()[node.output].shape;
  const int64_t positions = s.n * s.h * s.w;

  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::layer_norm, node.name)
                             .push({{"positions", positions},
                                    {"plane", s.h * s.w},
                                    {"channels", s.c},
                                    {"c4", channels4(s)},
                                    {"eps", std::get<LayerNormAttrs>(node.attrs).eps}})
                             .read(tensor(node.inputs[0]))
                             .read(tensor(node.inputs[1]))
                             .read(tensor(node.inputs[2]))
                             .write(tensor(node.output))
                             .invocations(positions, kLocalSize, *options.device)
                             .build());
  // Per element: 2 for the mean, 5 for the variance sums, 5 to normalise and scale.
  k.flops = 12.0 * static_cast<double>(s.numel());
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::layerNorm(TensorRef x, TensorRef gamma, TensorRef beta, float eps, const std::string& name) {
  const std::string n = nodeName(name, "layer_norm");
  const Shape xs = checked(x, n).shape;
  for (const auto& [p, what] : {std::pair{gamma, "gamma"}, std::pair{beta, "beta"}}) {
    const TensorInfo& pi = checked(p, n);
    if (pi.kind != TensorKind::Constant)
      throw Error(ErrorKind::InvalidArgument, n + ": " + what + " must be a constant; '" + pi.name + "' is not");
    if (!(pi.shape == Shape{1, xs.c, 1, 1}))
      throw Error(ErrorKind::InvalidArgument,
                  n + ": " + what + " " + pi.shape.str() + ", expected 1x" + std::to_string(xs.c) + "x1x1");
  }
  if (!(eps > 0.0f)) throw Error(ErrorKind::InvalidArgument, n + ": eps must be positive");
  return addNode(n, {x.id, gamma.id, beta.id}, LayerNormAttrs{eps}, xs);
}

}  // namespace cogstereo
