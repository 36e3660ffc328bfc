#include "graph/node_signature.hpp"

#include <type_traits>

namespace cogstereo::graph {

namespace {

std::string pair(const char* what, int a, int b) {
  return std::string(" ") + what + " " + std::to_string(a) + "x" + std::to_string(b);
}

std::string one(const char* what, double v) {
  std::string s = std::to_string(v);
  s.erase(s.find_last_not_of('0') + 1);
  if (s.back() == '.') s.pop_back();
  return std::string(" ") + what + " " + s;
}

// The attributes that are not implied by the shapes; defaults left out.
std::string attributes(const NodeAttrs& attrs) {
  return std::visit(
      [](const auto& a) -> std::string {
        using A = std::decay_t<decltype(a)>;
        std::string s;
        if constexpr (std::is_same_v<A, Conv2dAttrs>) {
          const Conv2dParams& p = a.params;
          if (p.strideH != 1 || p.strideW != 1) s += pair("stride", p.strideH, p.strideW);
          if (p.padH || p.padW) s += pair("pad", p.padH, p.padW);
          if (p.dilationH != 1 || p.dilationW != 1) s += pair("dilation", p.dilationH, p.dilationW);
          if (p.groups != 1) s += one("groups", p.groups);
          if (a.hasResidual) s += one("+residual at", a.residualOffset);
        } else if constexpr (std::is_same_v<A, ConvTranspose2dAttrs>) {
          const ConvTranspose2dParams& p = a.params;
          s += pair("stride", p.strideH, p.strideW);
          if (p.padH || p.padW) s += pair("pad", p.padH, p.padW);
          if (p.outputPadH || p.outputPadW) s += pair("output pad", p.outputPadH, p.outputPadW);
        } else if constexpr (std::is_same_v<A, Conv3dAttrs> || std::is_same_v<A, ConvTranspose3dAttrs>) {
          if (a.params.stride != 1) s += one("stride", a.params.stride);
          if (a.params.pad) s += one("pad", a.params.pad);
        } else if constexpr (std::is_same_v<A, AttentionAttrs>) {
          s += one("heads", a.params.heads);
        } else if constexpr (std::is_same_v<A, BinaryAttrs>) {
          s += a.op == BinaryOp::Add ? " add" : " mul";
        } else if constexpr (std::is_same_v<A, ResizeAttrs>) {
          s += a.mode == ResizeMode::Nearest ? " nearest" : " bilinear";
        } else if constexpr (std::is_same_v<A, AvgPool2dAttrs>) {
          s += one("kernel", a.kernel) + one("stride", a.stride) + one("pad", a.pad);
        } else if constexpr (std::is_same_v<A, ContextUpsampleAttrs>) {
          if (a.convex) s += " convex";
        } else if constexpr (std::is_same_v<A, GeometryLookupAttrs>) {
          s += one("levels", a.levels) + one("radius", a.radius);
        } else if constexpr (std::is_same_v<A, ReduceAttrs>) {
          s += a.op == ReduceOp::Max ? " max" : " mean";
          s += a.axes == ReduceAxes::Spatial ? " over H, W" : " over C";
        } else if constexpr (std::is_same_v<A, LukssAnchorsAttrs> || std::is_same_v<A, LukssFitAttrs>) {
          s += one("knn", a.params.knn) + one("theta", a.params.theta);
        }
        return s;
      },
      attrs);
}

}  // namespace

std::string nodeSignature(const Graph& graph, int node) {
  const Graph::Node& n = graph.nodes().at(static_cast<size_t>(node));
  std::string s;
  for (int t : n.inputs) s += (s.empty() ? "" : ", ") + graph.tensors()[static_cast<size_t>(t)].shape.str();
  return s + " -> " + graph.tensors()[static_cast<size_t>(n.output)].shape.str() + attributes(n.attrs);
}

}  // namespace cogstereo::graph
