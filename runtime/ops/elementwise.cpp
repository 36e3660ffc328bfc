// Activations and broadcasting binary ops: one shader, the op a specialization constant.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
std::string dimError(const std::string& node, const Shape& a, const Shape& b) {
  return node + ": shapes " + a.str() + " and " + b.str() +
         " do not broadcast; each extent of the second must equal the first's or be 1";
}

Shape inferBinaryShape(const std::string& node, const Shape& a, const Shape& b) {
  const int64_t ad[5] = {a.n, a.c, a.d, a.h, a.w}, bd[5] = {b.n, b.c, b.d, b.h, b.w};
  for (int i = 0; i < 5; ++i)
    if (bd[i] != ad[i] && bd[i] != 1) throw Error(ErrorKind::InvalidArgument, dimError(node, a, b));
  return a;
}

NodeKernels planElementwise(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape out = graph.tensors()[node.output].shape;
  const int64_t total = packedTexels(out);
  if (total > INT32_MAX) throw Error(ErrorKind::Unsupported, node.name + ": " + out.str() + " exceeds 2^31 texels");

  int op = 0, act = 0;
  float alpha = 0.0f;
  bool broadcast = false;
  int32_t bStride[5] = {0, 0, 0, 0, 0};  // n, c4, depth, h, w
  int32_t splat = 0;
  const int aId = node.inputs[0];
  int bId = aId;  // unused for activations; bound so the layout stays fixed
  if (node.op == OpKind::Activation) {
    const auto& attrs = std::get<ActivationAttrs>(node.attrs);
    act = static_cast<int>(attrs.act.kind);
    alpha = attrs.act.alpha;
  } else {
    const auto& attrs = std::get<BinaryAttrs>(node.attrs);
    op = attrs.op == BinaryOp::Add ? 1 : 2;
    bId = node.inputs[1];
    const Shape b = graph.tensors()[bId].shape;
    broadcast = !(b == out);
    const int64_t bc4 = channels4(b);
    bStride[0] = static_cast<int32_t>(b.n == 1 ? 0 : bc4 * b.d * b.h * b.w);
    bStride[1] = static_cast<int32_t>(b.c == 1 ? 0 : b.d * b.h * b.w);
    bStride[2] = static_cast<int32_t>(b.d == 1 ? 0 : b.h * b.w);
    bStride[3] = static_cast<int32_t>(b.h == 1 ? 0 : b.w);
    bStride[4] = static_cast<int32_t>(b.w == 1 ? 0 : 1);
    splat = b.c == 1 && out.c > 1;
  }

  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::elementwise, node.name)
                             .spec({{"OP", op}, {"ACT", act}, {"BROADCAST", broadcast}})
                             .push({{"c4", channels4(out)},
                                    {"d", out.d},
                                    {"h", out.h},
                                    {"w", out.w},
                                    {"channels", out.c},
                                    {"alpha", alpha},
                                    {"bStrideN", bStride[0]},
                                    {"bStrideC4", bStride[1]},
                                    {"bStrideD", bStride[2]},
                                    {"bStrideH", bStride[3]},
                                    {"bStrideW", bStride[4]},
                                    {"bSplatChannel", splat}})
                             .read(tensor(aId))
                             .read(tensor(bId))
                             .write(tensor(node.output))
                             .texelBlocks(total, *options.device)
                             .build());
  k.flops = static_cast<double>(out.numel());
  return k;
}
}  // namespace

COGSTEREO_PLAN_WITH(Activation, planElementwise)
COGSTEREO_PLAN_WITH(Binary, planElementwise)

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::activation(TensorRef x, ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, activationName(act.kind));
  const Shape s = checked(x, n).shape;
  return addNode(n, {x.id}, ActivationAttrs{act}, s);
}

TensorRef Graph::binary(BinaryOp op, TensorRef a, TensorRef b, const std::string& name) {
  const std::string n = nodeName(name, op == BinaryOp::Add ? "add" : "mul");
  const Shape s = ops::inferBinaryShape(n, checked(a, n).shape, checked(b, n).shape);
  return addNode(n, {a.id, b.id}, BinaryAttrs{op}, s);
}

}  // namespace cogstereo
