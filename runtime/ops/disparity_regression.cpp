// IGEV's initial disparity: softmax over the depth and the expected bin
// (shaders/disparity_regression.comp), one invocation per pixel.
#include "cogstereo/error.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 64;
}  // namespace

NodeKernels planDisparityRegression(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape in = graph.tensors()[node.inputs[0]].shape;
  checkIndexRange(node.name, "logits volume", packedTexels(in));
  const int64_t pixels = in.n * in.h * in.w;

  KernelDispatch d;
  d.pipeline.shader = "disparity_regression";
  d.pipeline.spec = {kLocalSize};
  d.pipeline.bindings = {vk::BindingType::TexelBuffer, vk::BindingType::StorageBuffer};
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false},
                {KernelBinding::Source::Tensor, node.output, true}};
  foldGroups(ceilDiv(pixels, kLocalSize), *options.device, d.groups, node.name);
  d.push = {static_cast<uint32_t>(pixels), static_cast<uint32_t>(in.h * in.w), static_cast<uint32_t>(in.d), d.groups[0]};
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);

  NodeKernels k;
  k.dispatches.push_back(std::move(d));
  // Per logit: the max, two subtractions and exponentials, the sum, a divide, a multiply, an add.
  k.flops = 8.0 * static_cast<double>(in.numel());
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::disparityRegression(TensorRef logits, const std::string& name) {
  const std::string n = nodeName(name, "disparity_regression");
  const Shape s = checked(logits, n).shape;
  if (s.c != 1)
    throw Error(ErrorKind::InvalidArgument, n + ": logits " + s.str() + " have " + std::to_string(s.c) +
                                                " channels; expected a one-channel volume {N, 1, D, H, W}");
  return addNode(n, {logits.id}, DisparityRegressionAttrs{}, Shape{s.n, 1, s.h, s.w});
}

}  // namespace cogstereo
