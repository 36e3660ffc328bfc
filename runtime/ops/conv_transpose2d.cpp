// ConvTranspose2d (groups 1): shape inference and the phase-decomposed implicit GEMM plan
// (shaders/conv_transpose_gemm.comp). Weights are re-laid out here, once, at compile.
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

Shape inferConvTranspose2dShape(const std::string& node, const Shape& x, const Shape& w, const Shape* bias,
                                const ConvTranspose2dParams& p) {
  auto fail = [&](const std::string& why) { throw Error(ErrorKind::InvalidArgument, node + ": " + why); };
  if (p.strideH < 1 || p.strideW < 1) fail("stride must be >= 1");
  if (p.padH < 0 || p.padW < 0 || p.outputPadH < 0 || p.outputPadW < 0) fail("padding must be >= 0");
  if (p.outputPadH >= p.strideH || p.outputPadW >= p.strideW) fail("output padding must be smaller than the stride");
  if (w.n != x.c)
    fail("weight " + w.str() + " expects " + std::to_string(w.n) + " input channels, input " + x.str() + " has " +
         std::to_string(x.c));
  if (bias && !(*bias == Shape{1, w.c, 1, 1}))
    fail("bias " + bias->str() + ", expected 1x" + std::to_string(w.c) + "x1x1");
  const int64_t oh = (x.h - 1) * p.strideH - 2 * p.padH + w.h + p.outputPadH;
  const int64_t ow = (x.w - 1) * p.strideW - 2 * p.padW + w.w + p.outputPadW;
  if (oh < 1 || ow < 1) fail("the output would be " + std::to_string(oh) + "x" + std::to_string(ow));
  return {x.n, w.c, oh, ow};
}
}  // namespace

NodeKernels planConvTranspose2d(const Graph& graph, const Graph::Node& node, const PlanOptions& opt) {
  const auto& attrs = std::get<ConvTranspose2dAttrs>(node.attrs);
  const auto& p = attrs.params;
  const Shape x = graph.tensors()[node.inputs[0]].shape;
  const Shape w = graph.tensors()[node.inputs[1]].shape;  // {Cin, Cout, KH, KW}
  const Shape y = graph.tensors()[node.output].shape;
  const int64_t cin4 = channels4(x), cout4 = channels4(y), taps = w.h * w.w;
  checkIndexRange(node.name, "weight", taps * cin4 * 4 * cout4);

  NodeKernels k;
  k.prepared.push_back(packGemmWeights(graph.constants().at(node.inputs[1]), true, cin4, cout4));
  k.prepared.push_back(packBias(attrs.hasBias ? &graph.constants().at(node.inputs[2]) : nullptr, y.c));

  const GemmTiles tiles = gemmTiles(cout4, *opt.device);
  // Pixel tiles cover the largest phase (phases differ by at most one row and column); tiles
  // beyond the device's x limit fold into z.
  const int64_t phases = int64_t{p.strideH} * p.strideW;
  const int64_t maxPhasePixels = ceilDiv(y.h, p.strideH) * ceilDiv(y.w, p.strideW);
  const int64_t mTiles = ceilDiv(maxPhasePixels, int64_t{tiles.LM} * tiles.TM);
  DispatchBuilder d(vk::Shader::conv_transpose_gemm, node.name);
  k.dispatches.push_back(
      specifyTiles(d, tiles)
          .spec({{"KH", w.h},
                 {"KW", w.w},
                 {"SH", p.strideH},
                 {"SW", p.strideW},
                 {"PH", p.padH},
                 {"PW", p.padW},
                 {"ACT", static_cast<int>(attrs.act.kind)}})
          .push({{"inH", x.h},
                 {"inW", x.w},
                 {"cin4", cin4},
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
  k.flops = 2.0 * static_cast<double>(y.n * w.n * w.c) *
            static_cast<double>(tapsUsed(x.h, y.h, w.h, p.strideH, p.padH)) *
            static_cast<double>(tapsUsed(x.w, y.w, w.w, p.strideW, p.padW));
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::convTranspose2d(TensorRef x, TensorRef weight, std::optional<TensorRef> bias,
                                 ConvTranspose2dParams params, ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "conv_transpose2d");
  const ConvInputs in = convInputs(n, x, weight, bias);
  const Shape s = ops::inferConvTranspose2dShape(n, in.x, in.weight, in.bias ? &*in.bias : nullptr, params);
  return addNode(n, in.ids, ConvTranspose2dAttrs{params, act, bias.has_value()}, s);
}

}  // namespace cogstereo
