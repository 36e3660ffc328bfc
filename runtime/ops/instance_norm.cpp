// InstanceNorm2d: one workgroup per (n, 4-channel texel plane), a fixed-tree reduction in
// shared memory (shaders/instance_norm.comp). One dispatch: the statistics never leave the
// workgroup, so no scratch buffer and no second pass over memory from another dispatch. That
// leaves a GPU idle where planes are few and large (IGEV's stem: 8 workgroups), so on GPUs such
// a plane is cut into slices, each slice's statistics go to scratch from a workgroup of its own,
// and a second dispatch combines them in a fixed order and normalises chunk by chunk
// (instance_norm_slices.comp, instance_norm_apply.comp): deterministic too.
#include <algorithm>

#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
// A multiple of lavapipe's 8 lanes; large enough that a 19,200-pixel plane is 300 texels per
// invocation, small enough that the 6-level tree's barriers stay cheap on lavapipe.
constexpr uint32_t kLocalSize = 64;

// GPUs: planes of more texels than a slice are sliced, 64 texels per invocation, 64 slices at
// most (the apply pass re-reads every slice's statistics); the apply pass's workgroups take 16
// texels per invocation.
constexpr int64_t kSliceTexels = 64 * kLocalSize;
constexpr int64_t kMaxSlices = 64;
constexpr int64_t kChunkTexels = 16 * kLocalSize;

NodeKernels planSliced(const Graph::Node& node, const Shape& s, const InstanceNormAttrs& attrs, const DeviceInfo& dev) {
  const int64_t planes = s.n * channels4(s), plane = s.h * s.w;
  const int64_t sliceLen = ceilDiv(plane, std::min(kMaxSlices, ceilDiv(plane, kSliceTexels)));
  const int64_t slices = ceilDiv(plane, sliceLen);  // none empty
  const int64_t chunks = ceilDiv(plane, kChunkTexels);
  NodeKernels k;
  k.scratchBytes = {static_cast<uint64_t>(planes * slices * 2 * 16)};
  k.dispatches.push_back(DispatchBuilder(vk::Shader::instance_norm_slices, node.name)
                             .spec({{"local_size_x", kLocalSize}})
                             .push({{"planes", planes}, {"plane", plane}, {"slices", slices}, {"sliceLen", sliceLen}})
                             .read(tensor(node.inputs[0]))
                             .write(scratch(0))
                             .foldedGroups(static_cast<uint64_t>(planes * slices), dev)
                             .build());
  k.dispatches.push_back(DispatchBuilder(vk::Shader::instance_norm_apply, node.name)
                             .spec({{"local_size_x", kLocalSize}, {"ACT", static_cast<int>(attrs.act.kind)}})
                             .push({{"planes", planes},
                                    {"plane", plane},
                                    {"slices", slices},
                                    {"sliceLen", sliceLen},
                                    {"chunks", chunks},
                                    {"chunkLen", kChunkTexels},
                                    {"c4", channels4(s)},
                                    {"channels", s.c},
                                    {"eps", attrs.eps},
                                    {"alpha", attrs.act.alpha}})
                             .read(tensor(node.inputs[0]))
                             .read(scratch(0))
                             .write(tensor(node.output))
                             .foldedGroups(static_cast<uint64_t>(planes * chunks), dev)
                             .build());
  return k;
}

}  // namespace

NodeKernels planInstanceNorm(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape s = graph.tensors()[node.output].shape;
  const auto& attrs = std::get<InstanceNormAttrs>(node.attrs);
  // Per element: 2 for the mean, 5 for the variance sums, 3 to normalise, 1 for the activation.
  const double flops = 11.0 * static_cast<double>(s.numel());
  if (!options.device->isCpu() && s.h * s.w > kSliceTexels) {
    NodeKernels k = planSliced(node, s, attrs, *options.device);
    k.flops = flops;
    return k;
  }
  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::instance_norm, node.name)
                             .spec({{"local_size_x", kLocalSize}, {"ACT", static_cast<int>(attrs.act.kind)}})
                             .push({{"planes", s.n * channels4(s)},
                                    {"plane", s.h * s.w},
                                    {"c4", channels4(s)},
                                    {"channels", s.c},
                                    {"eps", attrs.eps},
                                    {"alpha", attrs.act.alpha}})
                             .read(tensor(node.inputs[0]))
                             .write(tensor(node.output))
                             .foldedGroups(static_cast<uint64_t>(s.n * channels4(s)), *options.device)
                             .build());
  k.flops = flops;
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::instanceNorm(TensorRef x, float eps, ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "instance_norm");
  const Shape xs = checked(x, n).shape;
  // PyTorch refuses it too: a single value has no spread to normalise by.
  if (xs.h * xs.w < 2)
    throw Error(ErrorKind::InvalidArgument, n + ": instance norm needs more than 1 spatial element, got " + xs.str());
  if (!(eps > 0.0f)) throw Error(ErrorKind::InvalidArgument, n + ": eps must be positive");
  return addNode(n, {x.id}, InstanceNormAttrs{eps, act}, xs);
}

}  // namespace cogstereo
