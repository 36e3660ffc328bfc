// blend (shaders/blend.comp): a * w + b * (1 - w), the gate of Selective-IGEV's Selective
// Recurrent Unit between its small- and large-kernel GRUs. One invocation per output texel.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

NodeKernels planBlend(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape y = graph.tensors()[node.output].shape;
  const Shape w = graph.tensors()[node.inputs[2]].shape;
  const int64_t total = packedTexels(y);

  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::blend, node.name)
                             .spec({{"SHARED_WEIGHT", w.c == 1 && y.c > 1}})
                             .push({{"plane", y.h * y.w}, {"c4", channels4(y)}, {"channels", y.c}})
                             .read(tensor(node.inputs[0]))
                             .read(tensor(node.inputs[1]))
                             .read(tensor(node.inputs[2]))
                             .write(tensor(node.output))
                             .texelBlocks(total, *options.device)
                             .build());
  k.flops = static_cast<double>(y.numel()) * 4.0;  // two multiplies, a subtraction and an add
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::blend(TensorRef a, TensorRef b, TensorRef weight, const std::string& name) {
  const std::string n = nodeName(name, "blend");
  const Shape as = checked(a, n).shape, bs = checked(b, n).shape, ws = checked(weight, n).shape;
  if (!(bs == as)) throw Error(ErrorKind::InvalidArgument, n + ": b " + bs.str() + " must have a's shape " + as.str());
  const Shape oneChannel{as.n, 1, as.h, as.w};
  if (!(ws == as) && !(ws == oneChannel))
    throw Error(ErrorKind::InvalidArgument, n + ": weight " + ws.str() + " fits neither a " + as.str() +
                                                " nor one channel of it, " + oneChannel.str());
  return addNode(n, {a.id, b.id, weight.id}, BlendAttrs{}, as);
}

}  // namespace cogstereo
