// IGEV's final upsampling (shaders/context_upsample.comp): softmax over the 9 logits of each
// full-resolution pixel and the weighted sum of the 3x3 window of scale * disp, in one pass;
// RAFT-Stereo's convex upsampling is the same kernel reading its logits at low resolution.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

NodeKernels planContextUpsample(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const auto& attrs = std::get<ContextUpsampleAttrs>(node.attrs);
  const Shape disp = graph.tensors()[node.inputs[0]].shape;
  const Shape logits = graph.tensors()[node.inputs[1]].shape;
  const Shape y = graph.tensors()[node.output].shape;
  NodeKernels k;
  const int64_t total = y.n * y.h * disp.w;  // cells: the f pixels of an output row under one disparity pixel
  k.dispatches.push_back(DispatchBuilder(vk::Shader::context_upsample, node.name)
                             .spec({{"F", y.h / disp.h}, {"CONVEX", attrs.convex ? 1 : 0}})
                             .push({{"h", disp.h}, {"w", disp.w}, {"scale", attrs.scale}, {"c4s", channels4(logits)}})
                             .read(tensor(node.inputs[0]))
                             .read(tensor(node.inputs[1]))
                             .write(tensor(node.output))
                             .texelBlocks(total, *options.device)
                             .build());
  // Per pixel: softmax (9 subtracts, exps, adds and divides) and 9 scales, multiplies and adds.
  k.flops = static_cast<double>(y.numel()) * 63.0;
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::contextUpsample(TensorRef disp, TensorRef logits, float scale, const std::string& name) {
  const std::string n = nodeName(name, "context_upsample");
  const Shape ds = checked(disp, n).shape, ls = checked(logits, n).shape;
  if (ds.c != 1) throw Error(ErrorKind::InvalidArgument, n + ": disp " + ds.str() + " must have 1 channel");
  if (ls.c != 9) throw Error(ErrorKind::InvalidArgument, n + ": logits " + ls.str() + " must have 9 channels");
  if (ls.n != ds.n)
    throw Error(ErrorKind::InvalidArgument, n + ": logits " + ls.str() + " and disp " + ds.str() + " differ in batch");
  if (ls.h % ds.h != 0 || ls.w % ds.w != 0 || ls.h / ds.h != ls.w / ds.w)
    throw Error(ErrorKind::InvalidArgument, n + ": logits " + ls.str() + " must be an integer multiple f of disp " +
                                                ds.str() + ", the same f on both axes");
  return addNode(n, {disp.id, logits.id}, ContextUpsampleAttrs{scale, false}, Shape{ds.n, 1, ls.h, ls.w});
}

TensorRef Graph::convexUpsample(TensorRef disp, TensorRef mask, int factor, float scale, const std::string& name) {
  const std::string n = nodeName(name, "convex_upsample");
  const Shape ds = checked(disp, n).shape, ms = checked(mask, n).shape;
  if (ds.c != 1) throw Error(ErrorKind::InvalidArgument, n + ": disp " + ds.str() + " must have 1 channel");
  if (factor < 1)
    throw Error(ErrorKind::InvalidArgument, n + ": factor must be at least 1, got " + std::to_string(factor));
  const Shape want{ds.n, 9 * int64_t{factor} * factor, ds.h, ds.w};
  if (!(ms == want))
    throw Error(ErrorKind::InvalidArgument, n + ": mask " + ms.str() + " does not fit disp " + ds.str() +
                                                " at factor " + std::to_string(factor) +
                                                "; expected {N, 9*f*f, h, w} = " + want.str());
  return addNode(n, {disp.id, mask.id}, ContextUpsampleAttrs{scale, true},
                 Shape{ds.n, 1, factor * ds.h, factor * ds.w});
}

}  // namespace cogstereo
