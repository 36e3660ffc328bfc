// Group-wise correlation volume (shaders/gwc_volume.comp). One invocation per block of output
// texels (n, 4 groups, y) x 4 consecutive x x 8 disparities: the block reads the right
// features at 11 positions instead of 32, and the texel reads are what the kernel costs.
#include <algorithm>

#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 64;
// Disparities and consecutive x per invocation: a block reads the right features at
// x + d - 1 positions. 4 x 8 measured as fast as 8 x 8, 4 x 16 and 8 x 16 on lavapipe (all
// 12-14 ms at IGEV's size, where the stores alone take about 11), with the fewest registers;
// still 2 x 6 x 4,800 invocations for 8 groups x 48 disparities at 120x160.
constexpr int64_t kDisparitiesPerInvocation = 8;
constexpr int64_t kXPerInvocation = 4;
}  // namespace

NodeKernels planGwcVolume(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const auto& attrs = std::get<GwcVolumeAttrs>(node.attrs);
  const Shape in = graph.tensors()[node.inputs[0]].shape;
  const Shape out = graph.tensors()[node.output].shape;
  const int64_t perGroup = in.c / attrs.groups;
  const int64_t chunks = ceilDiv(attrs.disparities, kDisparitiesPerInvocation);
  const int64_t xBlocks = ceilDiv(out.w, kXPerInvocation);
  const int64_t invocations = out.n * channels4(out) * chunks * out.h * xBlocks;
  checkIndexRange(node.name, "invocation grid", invocations);

  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::gwc_volume, node.name)
                             .spec({{"CPG", perGroup}, {"DPI", kDisparitiesPerInvocation}, {"XPI", kXPerInvocation}})
                             .push({{"total", invocations},
                                    {"W", in.w},
                                    {"H", in.h},
                                    {"D", attrs.disparities},
                                    {"chunks", chunks},
                                    {"g4s", channels4(out)},
                                    {"c4s", channels4(in)},
                                    {"xBlocks", xBlocks}})
                             .read(tensor(node.inputs[0]))
                             .read(tensor(node.inputs[1]))
                             .write(tensor(node.output))
                             .invocations(invocations, kLocalSize, *options.device)
                             .build());
  // A multiply and an add per channel and output element, then the divide.
  k.flops = static_cast<double>(out.numel()) * (2.0 * static_cast<double>(perGroup) + 1.0);
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::gwcVolume(TensorRef left, TensorRef right, int groups, int disparities, const std::string& name) {
  const std::string n = nodeName(name, "gwc_volume");
  const Shape l = checked(left, n).shape, r = checked(right, n).shape;
  if (!(l == r))
    throw Error(ErrorKind::InvalidArgument,
                n + ": left " + l.str() + " and right " + r.str() + " must have the same shape");
  if (groups < 1 || l.c % groups != 0)
    throw Error(ErrorKind::InvalidArgument, n + ": " + std::to_string(l.c) + " channels do not split into " +
                                                std::to_string(groups) + " groups (C % groups must be 0)");
  if (disparities < 1)
    throw Error(ErrorKind::InvalidArgument, n + ": disparities must be at least 1, got " + std::to_string(disparities));
  Shape out{l.n, groups, l.h, l.w};
  out.d = disparities;
  return addNode(n, {left.id, right.id}, GwcVolumeAttrs{groups, disparities}, out);
}

}  // namespace cogstereo
