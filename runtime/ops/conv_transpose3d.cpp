// ConvTranspose3d: shape inference and the phase-decomposed implicit-GEMM plan
// (shaders/conv_transpose3d_gemm.comp). Weights are re-laid out here, once, at compile.
#include <algorithm>

#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/gemm_tiles.hpp"
#include "ops/gemm_weights.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {

std::string str(int64_t v) { return std::to_string(v); }

// Output indices of one axis that take tap k (o = i * stride - pad + k for some input i), for
// the exact FLOP count: padding trims taps at the borders.
int64_t tapsUsed(int64_t in, int64_t out, int64_t k, int64_t stride, int64_t pad) {
  int64_t n = 0;
  for (int64_t t = 0; t < k; ++t)
    for (int64_t i = 0; i < in; ++i) {
      const int64_t o = i * stride - pad + t;
      n += o >= 0 && o < out;
    }
  return n;
}

Shape inferConvTranspose3dShape(const std::string& node, const Shape& x, const Shape& w, const Shape* bias,
                                const Conv3dParams& p) {
  auto fail = [&](const std::string& why) { throw Error(ErrorKind::InvalidArgument, node + ": " + why); };
  if (p.stride < 1) fail("stride " + str(p.stride) + ", expected >= 1");
  if (p.pad < 0) fail("padding " + str(p.pad) + ", expected >= 0");
  if (w.n != x.c)
    fail("weight " + w.str() + " expects " + str(w.n) + " input channels, input " + x.str() + " has " + str(x.c));
  if (bias && !(*bias == Shape{1, w.c, 1, 1})) fail("bias " + bias->str() + ", expected 1x" + str(w.c) + "x1x1");
  Shape y{x.n, w.c, (x.h - 1) * p.stride - 2 * p.pad + w.h, (x.w - 1) * p.stride - 2 * p.pad + w.w};
  y.d = (x.d - 1) * p.stride - 2 * p.pad + w.d;
  if (y.d < 1 || y.h < 1 || y.w < 1)
    fail("the output would be " + str(y.d) + "x" + str(y.h) + "x" + str(y.w) + " (D x H x W)");
  return y;
}
}  // namespace

NodeKernels planConvTranspose3d(const Graph& graph, const Graph::Node& node, const PlanOptions& opt) {
  const auto& attrs = std::get<ConvTranspose3dAttrs>(node.attrs);
  const Conv3dParams& p = attrs.params;
  const Shape x = graph.tensors()[node.inputs[0]].shape;
  const Shape w = graph.tensors()[node.inputs[1]].shape;  // {Cin, Cout, KH, KW}, d = KD
  const Shape y = graph.tensors()[node.output].shape;
  const int64_t cin4 = channels4(x), cout4 = channels4(y), taps = w.d * w.h * w.w;
  checkIndexRange(node.name, "weight", taps * cin4 * 4 * cout4);

  NodeKernels k;
  k.prepared.push_back(packGemmWeights(graph.constants().at(node.inputs[1]), true, cin4, cout4));
  k.prepared.push_back(packBias(attrs.hasBias ? &graph.constants().at(node.inputs[2]) : nullptr, y.c));

  const GemmTiles tiles = gemmTiles(cout4, *opt.device);
  // Voxel tiles cover the largest phase (phases differ by at most one index per axis); tiles
  // beyond the device's x limit fold into z.
  const int64_t s = p.stride;
  const int64_t phases = s * s * s;
  const int64_t maxPhaseVoxels = ceilDiv(y.d, s) * ceilDiv(y.h, s) * ceilDiv(y.w, s);
  const int64_t mTiles = ceilDiv(maxPhaseVoxels, int64_t{tiles.LM} * tiles.TM);
  DispatchBuilder d(vk::Shader::conv_transpose3d_gemm, node.name);
  k.dispatches.push_back(
      specifyTiles(d, tiles)
          .spec({{"KD", w.d},
                 {"KH", w.h},
                 {"KW", w.w},
                 {"S", p.stride},
                 {"P", p.pad},
                 {"ACT", static_cast<int>(attrs.act.kind)}})
          .push({{"inD", x.d},
                 {"inH", x.h},
                 {"inW", x.w},
                 {"cin4", cin4},
                 {"outD", y.d},
                 {"outH", y.h},
                 {"outW", y.w},
                 {"cout", y.c},
                 {"cout4", cout4},
                 {"alpha", attrs.act.alpha}})
          .read(tensor(node.inputs[0]))
          .read(prepared(0))
          .read(prepared(1))
          .write(tensor(node.output))
          .tiledGroups(mTiles, ceilDiv(cout4, int64_t{tiles.LN} * tiles.TN4), y.n * phases, *opt.device)
          .build());

  // 2 x MAC over the taps that land inside the output.
  k.flops = 2.0 * static_cast<double>(y.n * w.n * w.c) * static_cast<double>(tapsUsed(x.d, y.d, w.d, s, p.pad)) *
            static_cast<double>(tapsUsed(x.h, y.h, w.h, s, p.pad)) *
            static_cast<double>(tapsUsed(x.w, y.w, w.w, s, p.pad));
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::convTranspose3d(TensorRef x, TensorRef weight, std::optional<TensorRef> bias, Conv3dParams params,
                                 ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "conv_transpose3d");
  const ConvInputs in = convInputs(n, x, weight, bias);
  const Shape s = ops::inferConvTranspose3dShape(n, in.x, in.weight, in.bias ? &*in.bias : nullptr, params);
  return addNode(n, in.ids, ConvTranspose3dAttrs{params, act, bias.has_value()}, s);
}

}  // namespace cogstereo
