// Layout changes without arithmetic: reshape (one packed layout, so a buffer copy) and
// depthToChannels (shaders/depth_to_channels.comp: a one-channel volume's depth slices become
// the lanes of channel texels).
#include "cogstereo/error.hpp"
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
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false}, {KernelBinding::Source::Tensor, node.output, true}};
  NodeKernels k;
  k.dispatches.push_back(std::move(d));
  return k;
}

NodeKernels planDepthToChannels(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape x = graph.tensors()[node.inputs[0]].shape;
  const Shape y = graph.tensors()[node.output].shape;
  checkIndexRange(node.name, "input", packedTexels(x));
  checkIndexRange(node.name, "output", packedTexels(y));
  KernelDispatch d;
  d.pipeline.shader = "depth_to_channels";
  d.pipeline.spec = {kLocalSize};
  d.pipeline.bindings = {vk::BindingType::TexelBuffer, vk::BindingType::StorageBuffer};
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false}, {KernelBinding::Source::Tensor, node.output, true}};
  const int64_t total = packedTexels(y);
  foldGroups(ceilDiv(total, kLocalSize), *options.device, d.groups, node.name);
  d.push = {static_cast<uint32_t>(total), static_cast<uint32_t>(y.c), static_cast<uint32_t>(channels4(y)),
            static_cast<uint32_t>(y.h * y.w), d.groups[0]};
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);
  NodeKernels k;
  k.dispatches.push_back(std::move(d));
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
