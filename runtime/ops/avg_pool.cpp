// avg_pool2d (shaders/avg_pool.comp): one invocation per output texel, the window's taps
// summed in PyTorch's order. Kernel, stride and pad are specialization constants.
#include "cogstereo/error.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 128;
constexpr uint32_t kPerInvocation = 8;
}  // namespace

NodeKernels planAvgPool2d(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const auto& a = std::get<AvgPool2dAttrs>(node.attrs);
  const Shape x = graph.tensors()[node.inputs[0]].shape;
  const Shape y = graph.tensors()[node.output].shape;
  checkIndexRange(node.name, "input", packedTexels(x));
  checkIndexRange(node.name, "output", packedTexels(y));

  KernelDispatch d;
  d.pipeline.shader = "avg_pool";
  d.pipeline.spec = {kLocalSize, kPerInvocation, static_cast<uint32_t>(a.kernel), static_cast<uint32_t>(a.stride),
                     static_cast<uint32_t>(a.pad)};
  d.pipeline.bindings = {vk::BindingType::TexelBuffer, vk::BindingType::StorageBuffer};
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false}, {KernelBinding::Source::Tensor, node.output, true}};
  const int64_t total = packedTexels(y);
  foldGroups(ceilDiv(total, kLocalSize * kPerInvocation), *options.device, d.groups, node.name);
  d.push = {static_cast<uint32_t>(total), static_cast<uint32_t>(x.h), static_cast<uint32_t>(x.w),
            static_cast<uint32_t>(y.h), static_cast<uint32_t>(y.w), d.groups[0]};
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);

  NodeKernels k;
  k.dispatches.push_back(std::move(d));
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
    throw Error(ErrorKind::InvalidArgument, n + ": kernel " + std::to_string(kernel) + ", stride " + std::to_string(stride) +
                                                ", pad " + std::to_string(pad) +
                                                "; expected kernel >= 1, stride >= 1 and 0 <= pad <= kernel / 2");
  const int64_t outH = (xs.h + 2 * pad - kernel) / stride + 1, outW = (xs.w + 2 * pad - kernel) / stride + 1;
  if (xs.h + 2 * pad < kernel || xs.w + 2 * pad < kernel)
    throw Error(ErrorKind::InvalidArgument, n + ": input " + xs.str() + " padded by " + std::to_string(pad) +
                                                " is smaller than the kernel " + std::to_string(kernel));
  return addNode(n, {x.id}, AvgPool2dAttrs{kernel, stride, pad}, Shape{xs.n, xs.c, outH, outW});
}

}  // namespace cogstereo
