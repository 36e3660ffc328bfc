// IGEV's geometry encoding lookup (shaders/geometry_lookup.comp): one invocation per pixel,
// both pyramids pooled on the fly from the level-0 volume and correlation, so there is no
// pyramid to build or store and each of the 32 lookups per frame reads only the taps it needs.
// A node without the volume (Graph::correlationLookup, RAFT-Stereo's) runs the same kernel with
// no groups.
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

NodeKernels planGeometryLookup(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const auto& attrs = std::get<GeometryLookupAttrs>(node.attrs);
  const bool withGeo = node.inputs.size() == 3;
  const int corrInput = withGeo ? 1 : 0;
  const Shape corr = graph.tensors()[node.inputs[corrInput]].shape;
  const Shape out = graph.tensors()[node.output].shape;
  const int64_t groups = withGeo ? graph.tensors()[node.inputs[0]].shape.c : 0;
  const int64_t depth = withGeo ? graph.tensors()[node.inputs[0]].shape.d : 1;
  const int64_t pixels = out.n * out.h * out.w;

  NodeKernels k;
  k.dispatches.push_back(
      DispatchBuilder(vk::Shader::geometry_lookup, node.name)
          .spec({{"G", groups}, {"R", attrs.radius}, {"LEVELS", attrs.levels}})
          .push({{"total", pixels}, {"W", out.w}, {"H", out.h}, {"D", depth}, {"w4s", channels4(corr)}})
          // Without a volume the correlation fills the volume's binding too; no group reads it.
          .read(tensor(node.inputs[0]))
          .read(tensor(node.inputs[corrInput]))
          .read(tensor(node.inputs[corrInput + 1]))
          .write(tensor(node.output))
          .invocations(pixels, kLocalSize, *options.device)
          .build());
  // Per output value: 2^level - 1 pooling adds and multiplies per tap read (two reads), the
  // position (2 or 4) and the blend (4).
  double perPixel = 0.0;
  const double taps = 2.0 * attrs.radius + 1.0;
  for (int i = 0; i < attrs.levels; ++i) {
    const double pooling = 2.0 * 2.0 * ((1 << i) - 1);
    perPixel += taps * (static_cast<double>(groups) * (pooling + 6.0) + (pooling + 8.0));
  }
  k.flops = perPixel * static_cast<double>(pixels);
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::geometryLookup(TensorRef geo, TensorRef corr, TensorRef disp, int levels, int radius,
                                const std::string& name) {
  const std::string n = nodeName(name, "geometry_lookup");
  const Shape g = checked(geo, n).shape, c = checked(corr, n).shape, d = checked(disp, n).shape;
  const Shape wantCorr{g.n, g.w, g.h, g.w}, wantDisp{g.n, 1, g.h, g.w};
  if (!(c == wantCorr))
    throw Error(ErrorKind::InvalidArgument, n + ": corr " + c.str() + " does not fit geo " + g.str() +
                                                "; expected {N, W, H, W} = " + wantCorr.str());
  if (!(d == wantDisp))
    throw Error(ErrorKind::InvalidArgument, n + ": disp " + d.str() + " does not fit geo " + g.str() +
                                                "; expected {N, 1, H, W} = " + wantDisp.str());
  if (levels < 1 || levels > kGeometryMaxLevels)
    throw Error(ErrorKind::InvalidArgument,
                n + ": levels must be 1 to " + std::to_string(kGeometryMaxLevels) + ", got " + std::to_string(levels));
  if ((g.d >> (levels - 1)) < 1 || (g.w >> (levels - 1)) < 1)
    throw Error(ErrorKind::InvalidArgument, n + ": " + std::to_string(levels) + " levels pool depth " +
                                                std::to_string(g.d) + " or width " + std::to_string(g.w) +
                                                " to nothing (each level halves them, rounding down)");
  if (radius < 0)
    throw Error(ErrorKind::InvalidArgument, n + ": radius must be at least 0, got " + std::to_string(radius));
  const Shape out{g.n, int64_t{levels} * (2 * radius + 1) * (g.c + 1), g.h, g.w};
  return addNode(n, {geo.id, corr.id, disp.id}, GeometryLookupAttrs{levels, radius}, out);
}

TensorRef Graph::correlationLookup(TensorRef corr, TensorRef disp, int levels, int radius, const std::string& name) {
  const std::string n = nodeName(name, "correlation_lookup");
  const Shape c = checked(corr, n).shape, d = checked(disp, n).shape;
  if (c.d != 1 || c.c != c.w)
    throw Error(ErrorKind::InvalidArgument, n + ": corr " + c.str() + " is not an all-pairs correlation {N, W, H, W}");
  const Shape wantDisp{c.n, 1, c.h, c.w};
  if (!(d == wantDisp))
    throw Error(ErrorKind::InvalidArgument, n + ": disp " + d.str() + " does not fit corr " + c.str() +
                                                "; expected {N, 1, H, W} = " + wantDisp.str());
  if (levels < 1 || levels > kGeometryMaxLevels)
    throw Error(ErrorKind::InvalidArgument,
                n + ": levels must be 1 to " + std::to_string(kGeometryMaxLevels) + ", got " + std::to_string(levels));
  if (radius < 0)
    throw Error(ErrorKind::InvalidArgument, n + ": radius must be at least 0, got " + std::to_string(radius));
  if ((c.w >> (levels - 1)) < 1)
    throw Error(ErrorKind::InvalidArgument, n + ": " + std::to_string(levels) + " levels pool width " +
                                                std::to_string(c.w) +
                                                " to nothing (each level halves it, rounding down)");
  const Shape out{c.n, int64_t{levels} * (2 * radius + 1), c.h, c.w};
  return addNode(n, {corr.id, disp.id}, GeometryLookupAttrs{levels, radius}, out);
}

}  // namespace cogstereo
