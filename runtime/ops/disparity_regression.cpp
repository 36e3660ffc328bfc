// IGEV's initial disparity: softmax over the depth and the expected bin
// (shaders/disparity_regression.comp), one invocation per pixel.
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

NodeKernels planDisparityRegression(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape in = graph.tensors()[node.inputs[0]].shape;
  const int64_t pixels = in.n * in.h * in.w;

  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::disparity_regression, node.name)
                             .push({{"total", pixels}, {"plane", in.h * in.w}, {"D", in.d}})
                             .read(tensor(node.inputs[0]))
                             .write(tensor(node.output))
                             .invocations(pixels, kLocalSize, *options.device)
                             .build());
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
