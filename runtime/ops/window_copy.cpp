// Replicate padding and cropping of images (shaders/window_copy.comp): both copy a window of
// the input, clamping to its edges, so they share one kernel.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
NodeKernels planWindowCopy(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  int32_t offsetY = 0, offsetX = 0;
  if (node.op == OpKind::Pad) {
    const auto& a = std::get<PadAttrs>(node.attrs);
    offsetY = -a.top;
    offsetX = -a.left;
  } else {
    const auto& a = std::get<CropAttrs>(node.attrs);
    offsetY = a.top;
    offsetX = a.left;
  }
  const Shape x = graph.tensors()[node.inputs[0]].shape;
  const Shape y = graph.tensors()[node.output].shape;
  NodeKernels k;
  const int64_t total = packedTexels(y);
  k.dispatches.push_back(
      DispatchBuilder(vk::Shader::window_copy, node.name)
          .push({{"inH", x.h}, {"inW", x.w}, {"outH", y.h}, {"outW", y.w}, {"offsetY", offsetY}, {"offsetX", offsetX}})
          .read(tensor(node.inputs[0]))
          .write(tensor(node.output))
          .texelBlocks(total, *options.device)
          .build());  // a copy: no FLOPs
  return k;
}
}  // namespace

COGSTEREO_PLAN_WITH(Pad, planWindowCopy)
COGSTEREO_PLAN_WITH(Crop, planWindowCopy)

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::pad(TensorRef x, int top, int bottom, int left, int right, PadMode mode, const std::string& name) {
  const std::string n = nodeName(name, "pad");
  const Shape xs = checked(x, n).shape;
  if (top < 0 || bottom < 0 || left < 0 || right < 0)
    throw Error(ErrorKind::InvalidArgument, n + ": pads (top " + std::to_string(top) + ", bottom " +
                                                std::to_string(bottom) + ", left " + std::to_string(left) + ", right " +
                                                std::to_string(right) + ") must not be negative");
  return addNode(n, {x.id}, PadAttrs{top, bottom, left, right, mode},
                 Shape{xs.n, xs.c, xs.h + top + bottom, xs.w + left + right});
}

TensorRef Graph::crop(TensorRef x, int top, int left, int64_t h, int64_t w, const std::string& name) {
  const std::string n = nodeName(name, "crop");
  const Shape xs = checked(x, n).shape;
  if (top < 0 || left < 0 || h < 1 || w < 1 || top + h > xs.h || left + w > xs.w)
    throw Error(ErrorKind::InvalidArgument, n + ": rows [" + std::to_string(top) + ", " + std::to_string(top + h) +
                                                ") and columns [" + std::to_string(left) + ", " +
                                                std::to_string(left + w) + ") are not inside " + xs.str());
  return addNode(n, {x.id}, CropAttrs{top, left}, Shape{xs.n, xs.c, h, w});
}

}  // namespace cogstereo
