// ConvTranspose2d (groups 1): shape inference and the phase-decomposed implicit GEMM plan
// (shaders/conv_transpose_gemm.comp). Weights are re-laid out here, once, at compile.
#include <algorithm>

#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/fused_activation.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/gemm_tiles.hpp"
#include "ops/gemm_weights.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {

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
  const int64_t cin4 = channels4(x), cout4 = channels4(y);
  NodeKernels k = gemmConvConstants(graph, node, true, attrs.hasBias);

  const GemmTiles tiles = gemmTiles(cout4, *opt.device, opt.useSharedMemory, opt.fp16Arithmetic);
  // Pixel tiles cover the largest phase (phases differ by at most one row and column); tiles
  // beyond the device's x limit fold into z.
  const int64_t phases = int64_t{p.strideH} * p.strideW;
  const int64_t maxPhasePixels = ceilDiv(y.h, p.strideH) * ceilDiv(y.w, p.strideW);
  const int64_t mTiles = ceilDiv(maxPhasePixels, int64_t{tiles.LM} * tiles.TM);
  DispatchBuilder d(opt.fp16Arithmetic ? vk::Shader::conv_transpose_gemm_f16 : vk::Shader::conv_transpose_gemm,
                    node.name);
  k.dispatches.push_back(
      specifyActivation(specifyShared(specifyTiles(bindConvOperands(node, d), tiles), opt.useSharedMemory), attrs.act)
          .spec({{"KH", w.h}, {"KW", w.w}, {"SH", p.strideH}, {"SW", p.strideW}, {"PH", p.padH}, {"PW", p.padW}})
          .push({{"inH", x.h},
                 {"inW", x.w},
                 {"cin4", cin4},
                 {"outH", y.h},
                 {"outW", y.w},
                 {"cout", y.c},
                 {"cout4", cout4}})
          .tiledGroups(mTiles, ceilDiv(cout4, int64_t{tiles.LN} * tiles.TN4), y.n * phases, *opt.device)
          .build());

  // 2 x MAC over the taps that land inside the output.
  k.flops = 2.0 * static_cast<double>(y.n * w.n * w.c) *
            static_cast<double>(transposedTapsUsed(x.h, y.h, w.h, p.strideH, p.padH)) *
            static_cast<double>(transposedTapsUsed(x.w, y.w, w.w, p.strideW, p.padW));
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
