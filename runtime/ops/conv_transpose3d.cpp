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
  const int64_t cin4 = channels4(x), cout4 = channels4(y);
  NodeKernels k = gemmConvConstants(graph, node, true, attrs.hasBias);

  const GemmTiles tiles = gemmTiles(cout4, *opt.device, opt.useSharedMemory, opt.fp16Arithmetic);
  // Voxel tiles cover the largest phase (phases differ by at most one index per axis); tiles
  // beyond the device's x limit fold into z.
  const int64_t s = p.stride;
  const int64_t phases = s * s * s;
  const int64_t maxPhaseVoxels = ceilDiv(y.d, s) * ceilDiv(y.h, s) * ceilDiv(y.w, s);
  const int64_t mTiles = ceilDiv(maxPhaseVoxels, int64_t{tiles.LM} * tiles.TM);
  DispatchBuilder d(opt.fp16Arithmetic ? vk::Shader::conv_transpose3d_gemm_f16 : vk::Shader::conv_transpose3d_gemm,
                    node.name);
  k.dispatches.push_back(
      specifyShared(specifyTiles(bindConvOperands(node, d), tiles), opt.useSharedMemory)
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
          .tiledGroups(mTiles, ceilDiv(cout4, int64_t{tiles.LN} * tiles.TN4), y.n * phases, *opt.device)
          .build());

  // 2 x MAC over the taps that land inside the output.
  k.flops = 2.0 * static_cast<double>(y.n * w.n * w.c) *
            static_cast<double>(transposedTapsUsed(x.d, y.d, w.d, s, p.pad)) *
            static_cast<double>(transposedTapsUsed(x.h, y.h, w.h, s, p.pad)) *
            static_cast<double>(transposedTapsUsed(x.w, y.w, w.w, s, p.pad));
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
