// IGEV's geometry encoding lookup (shaders/geometry_lookup.comp): one invocation per pixel,
// both pyramids pooled on the fly from the level-0 volume and correlation, so there is no
// pyramid to build or store and each of the 32 lookups per frame reads only the taps it needs.
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 64;
}  // namespace

NodeKernels planGeometryLookup(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const auto& attrs = std::get<GeometryLookupAttrs>(node.attrs);
  const Shape geo = graph.tensors()[node.inputs[0]].shape;
  const Shape corr = graph.tensors()[node.inputs[1]].shape;
  const Shape out = graph.tensors()[node.output].shape;
  checkIndexRange(node.name, "geometry volume", packedTexels(geo));
  checkIndexRange(node.name, "correlation", packedTexels(corr));
  checkIndexRange(node.name, "output", packedTexels(out));
  const int64_t pixels = out.n * out.h * out.w;

  KernelDispatch d;
  d.pipeline.shader = "geometry_lookup";
  d.pipeline.spec = {kLocalSize, static_cast<uint32_t>(geo.c), static_cast<uint32_t>(attrs.radius),
                     static_cast<uint32_t>(attrs.levels)};
  d.pipeline.bindings = {vk::BindingType::TexelBuffer, vk::BindingType::TexelBuffer, vk::BindingType::TexelBuffer,
                         vk::BindingType::StorageBuffer};
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false},
                {KernelBinding::Source::Tensor, node.inputs[1], false},
                {KernelBinding::Source::Tensor, node.inputs[2], false},
                {KernelBinding::Source::Tensor, node.output, true}};
  foldGroups(ceilDiv(pixels, kLocalSize), *options.device, d.groups, node.name);
  d.push = {static_cast<uint32_t>(pixels), static_cast<uint32_t>(geo.w), static_cast<uint32_t>(geo.h),
            static_cast<uint32_t>(geo.d),  static_cast<uint32_t>(channels4(corr)), d.groups[0]};
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);

  NodeKernels k;
  k.dispatches.push_back(std::move(d));
  // Per output value: 2^level - 1 pooling adds and multiplies per tap read (two reads), the
  // position (2 or 4) and the blend (4).
  double perPixel = 0.0;
  const double taps = 2.0 * attrs.radius + 1.0;
  for (int i = 0; i < attrs.levels; ++i) {
    const double pooling = 2.0 * 2.0 * ((1 << i) - 1);
    perPixel += taps * (static_cast<double>(geo.c) * (pooling + 6.0) + (pooling + 8.0));
  }
  k.flops = perPixel * static_cast<double>(pixels);
  return k;
}

}  // namespace cogstereo::ops
