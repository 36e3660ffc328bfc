// avg_pool2d (shaders/avg_pool.comp): one invocation per output texel, the window's taps
// summed in PyTorch's order. Kernel, stride and pad are specialization constants.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

NodeKernels planAvgPool2d(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const auto& a = std::get<AvgPool2dAttrs>(node.attrs);
  const Shape x = graph.tensors()[node.inputs[0]].shape;
  const Shape y = graph.tensors()[node.output].shape;
  NodeKernels k;
  const int64_t total = packedTexels(y);
  k.dispatches.push_back(DispatchBuilder(vk::Shader::avg_pool, node.name)
                             .spec({{"KERNEL", a.kernel}, {"STRIDE", a.stride}, {"PAD", a.pad}})
                             .push({{"inH", x.h}, {"inW", x.w}, {"outH", y.h}, {"outW", y.w}})
                             .read(tensor(node.inputs[0]))
                             .write(tensor(node.output))
                             .texelBlocks(total, *options.device)
                             .build());
  k.flops = static_cast<double>(y.numel()) * (a.kernel * a.kernel);  // adds, then one divide
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::avgPool2d(TensorRef x, int kernel, int stride, int pad, const std::string& name) {
  const std::string n = nodeName(name, "avg_pool2d");
  const Shape xs = checked(x, n).shape;
  // PyTorch's own limits: a positive kernel and stride, padding at most half the kernel.
  if (kernel < 1 || stride < 1 || pad < 0 || 2 * pad > kernel)
    throw Error(ErrorKind::InvalidArgument, n + ": kernel " + std::to_string(kernel) + ", stride " +
                                                std::to_string(stride) + ", pad " + std::to_string(pad) +
                                                "; expected kernel >= 1, stride >= 1 and 0 <= pad <= kernel / 2");
  const int64_t outH = (xs.h + 2 * pad - kernel) / stride + 1, outW = (xs.w + 2 * pad - kernel) / stride + 1;
  if (xs.h + 2 * pad < kernel || xs.w + 2 * pad < kernel)
    throw Error(ErrorKind::InvalidArgument, n + ": input " + xs.str() + " padded by " + std::to_string(pad) +
                                                " is smaller than the kernel " + std::to_string(kernel));
  return addNode(n, {x.id}, AvgPool2dAttrs{kernel, stride, pad}, Shape{xs.n, xs.c, outH, outW});
}

}  // namespace cogstereo
