// The elementwise gates of IGEV's ConvGRU (shaders/gru_gates.comp): r * h before conv_q, and
// the update ((1 - z) * h) + (z * q) after it. One pass over h; z and r are read from the one
// tensor the fused z/r convolution writes.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
NodeKernels planGruGate(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const bool update = node.op == OpKind::GruUpdate;
  const int zrId = node.inputs[update ? 1 : 0];
  const int hId = node.inputs[update ? 0 : 1];
  const int qId = update ? node.inputs[2] : hId;  // the reset gate binds h in q's slot: a fixed layout
  const Shape h = graph.tensors()[hId].shape;
  NodeKernels k;
  const int64_t total = packedTexels(h);
  k.dispatches.push_back(DispatchBuilder(vk::Shader::gru_gates, node.name)
                             .spec({{"UPDATE", update}, {"ALIGNED", h.c % 4 == 0}})
                             .push({{"plane", h.h * h.w}, {"c4", channels4(h)}, {"channels", h.c}})
                             .read(tensor(zrId))
                             .read(tensor(hId))
                             .read(tensor(qId))
                             .write(tensor(node.output))
                             .texelBlocks(total, *options.device)
                             .build());
  k.flops = static_cast<double>(h.numel()) * (update ? 4.0 : 1.0);
  return k;
}
}  // namespace

COGSTEREO_PLAN_WITH(GruReset, planGruGate)
COGSTEREO_PLAN_WITH(GruUpdate, planGruGate)

}  // namespace cogstereo::ops

namespace cogstereo {

namespace {
// zr must be cat[z, r] of h: h's shape with twice its channels.
void checkGruGates(const std::string& node, const Shape& zr, const Shape& h) {
  const Shape expected{h.n, 2 * h.c, h.h, h.w};
  if (!(zr == expected))
    throw Error(ErrorKind::InvalidArgument,
                node + ": zr " + zr.str() + " must be cat[z, r] of h " + h.str() + ": expected " + expected.str());
}
}  // namespace

TensorRef Graph::gruReset(TensorRef zr, TensorRef h, const std::string& name) {
  const std::string n = nodeName(name, "gru_reset");
  const Shape hs = checked(h, n).shape;
  checkGruGates(n, checked(zr, n).shape, hs);
  return addNode(n, {zr.id, h.id}, GruResetAttrs{}, hs);
}

TensorRef Graph::gruUpdate(TensorRef h, TensorRef zr, TensorRef q, const std::string& name) {
  const std::string n = nodeName(name, "gru_update");
  const Shape hs = checked(h, n).shape;
  checkGruGates(n, checked(zr, n).shape, hs);
  const Shape qs = checked(q, n).shape;
  if (!(qs == hs)) throw Error(ErrorKind::InvalidArgument, n + ": q " + qs.str() + " must have h's shape " + hs.str());
  return addNode(n, {h.id, zr.id, q.id}, GruUpdateAttrs{}, hs);
}

}  // namespace cogstereo
