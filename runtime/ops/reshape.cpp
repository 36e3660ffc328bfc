// Layout changes without arithmetic: reshape (one packed layout, so a buffer copy) and
// depthToChannels (shaders/depth_to_channels.comp: a one-channel volume's depth slices become
// the lanes of channel texels).
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 128;
}  // namespace

NodeKernels planReshape(const Graph&, const Graph::Node& node, const PlanOptions&) {
  // N x C4 planes of D * H * W texels either way: the bytes are the same.
  KernelDispatch d;
  d.copy = true;
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false},
                {KernelBinding::Source::Tensor, node.output, true}};
  NodeKernels k;
  k.dispatches.push_back(std::move(d));
  return k;
}

NodeKernels planDepthToChannels(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape y = graph.tensors()[node.output].shape;
  NodeKernels k;
  const int64_t total = packedTexels(y);
  k.dispatches.push_back(
      DispatchBuilder(vk::Shader::depth_to_channels, node.name)
          .push({{"total", total}, {"depth", y.c}, {"channels4", channels4(y)}, {"plane", y.h * y.w}})
          .read(tensor(node.inputs[0]))
          .write(tensor(node.output))
          .invocations(total, kLocalSize, *options.device)
          .build());
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::reshape(TensorRef x, Shape shape, const std::string& name) {
  const std::string n = nodeName(name, "reshape");
  const Shape xs = checked(x, n).shape;
  if (shape.n != xs.n || shape.c != xs.c || shape.d * shape.h * shape.w != xs.d * xs.h * xs.w || shape.numel() < 1)
    throw Error(ErrorKind::InvalidArgument, n + ": cannot view " + xs.str() + " as " + shape.str() +
                                                ": N and C must stay and D x H x W keep its size");
  return addNode(n, {x.id}, ReshapeAttrs{}, shape);
}

TensorRef Graph::depthToChannels(TensorRef volume, const std::string& name) {
  const std::string n = nodeName(name, "depth_to_channels");
  const Shape xs = checked(volume, n).shape;
  if (xs.c != 1) throw Error(ErrorKind::InvalidArgument, n + ": volume " + xs.str() + " must have one channel");
  return addNode(n, {volume.id}, DepthToChannelsAttrs{}, Shape{xs.n, xs.d, xs.h, xs.w});
}

}  // namespace cogstereo
