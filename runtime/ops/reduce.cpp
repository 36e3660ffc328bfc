// reduce (shaders/reduce.comp): a mean or max over the spatial axes or the channels, one
// invocation per output value's texel.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 64;
}  // namespace

NodeKernels planReduce(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const auto& a = std::get<ReduceAttrs>(node.attrs);
  const Shape x = graph.tensors()[node.inputs[0]].shape;
  const bool spatial = a.axes == ReduceAxes::Spatial;
  const int64_t total = spatial ? x.n * channels4(x) : x.n * x.h * x.w;
  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::reduce, node.name)
                             .spec({{"SPATIAL", spatial ? 1 : 0}, {"MAX", a.op == ReduceOp::Max ? 1 : 0}})
                             .push({{"total", total}, {"H", x.h}, {"W", x.w}, {"C", x.c}})
                             .read(tensor(node.inputs[0]))
                             .write(tensor(node.output))
                             .invocations(total, kLocalSize, *options.device)
                             .build());
  k.flops = static_cast<double>(x.numel());  // one add or max per value
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::reduce(TensorRef x, ReduceOp op, ReduceAxes axes, const std::string& name) {
  const std::string n = nodeName(name, "reduce");
  const Shape xs = checked(x, n).shape;
  const Shape out = axes == ReduceAxes::Spatial ? Shape{xs.n, xs.c, 1, 1} : Shape{xs.n, 1, xs.h, xs.w};
  return addNode(n, {x.id}, ReduceAttrs{op, axes}, out);
}

}  // namespace cogstereo
