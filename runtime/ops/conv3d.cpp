// Conv3d: shape inference and the implicit-GEMM plans (shaders/conv3d_gemm.comp, and
// shaders/conv3d_rows.comp for narrow inputs). Weights are re-laid out here, once, at compile.
#include <algorithm>
#include <iterator>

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
std::string kernelStr(const Shape& w) { return str(w.d) + "x" + str(w.h) + "x" + str(w.w); }

// Inputs of up to this many vec4 channel blocks run conv3d_rows (each input row segment read
// once for all KW taps). CPU time per run on lavapipe, 1 thread, gemm -> rows: corr_stem 8->8
// at 48x120x160 416 -> 280 ms, conv1.0 8->16 s2 81 -> 70 ms, conv1.1 16->16 111 -> 106 ms;
// at 8 blocks (32->32) rows no longer gains (49.5 -> 51 ms).
constexpr int64_t kRowsMaxCin4 = 4;

Shape inferConv3dShape(const std::string& node, const Shape& x, const Shape& w, const Shape* bias,
                       const Conv3dParams& p) {
  auto fail = [&](const std::string& why) { throw Error(ErrorKind::InvalidArgument, node + ": " + why); };
  if (p.stride < 1) fail("stride " + str(p.stride) + ", expected >= 1");
  if (p.pad < 0) fail("padding " + str(p.pad) + ", expected >= 0");
  if (w.c != x.c)
    fail("weight " + w.str() + " expects " + str(w.c) + " input channels, input " + x.str() + " has " + str(x.c));
  if (bias && !(*bias == Shape{1, w.n, 1, 1})) fail("bias " + bias->str() + ", expected 1x" + str(w.n) + "x1x1");
  if (x.d + 2 * p.pad < w.d || x.h + 2 * p.pad < w.h || x.w + 2 * p.pad < w.w)
    fail("input " + x.str() + " is smaller than the " + kernelStr(w) + " kernel (padding " + str(p.pad) + ")");
  Shape y{x.n, w.n, (x.h + 2 * p.pad - w.h) / p.stride + 1, (x.w + 2 * p.pad - w.w) / p.stride + 1};
  y.d = (x.d + 2 * p.pad - w.d) / p.stride + 1;
  return y;
}
}  // namespace

NodeKernels planConv3d(const Graph& graph, const Graph::Node& node, const PlanOptions& opt) {
  const auto& attrs = std::get<Conv3dAttrs>(node.attrs);
  const Shape x = graph.tensors()[node.inputs[0]].shape;
  const Shape w = graph.tensors()[node.inputs[1]].shape;  // {Cout, Cin, KH, KW}, d = KD
  const Shape y = graph.tensors()[node.output].shape;
  const int64_t cin4 = channels4(x), cout4 = channels4(y), taps = w.d * w.h * w.w, M = y.d * y.h * y.w;
  NodeKernels k = gemmConvConstants(graph, node, false, attrs.hasBias);

  // GPUs stage the operands in shared memory (conv3d_gemm's USE_SHARED) whatever the width;
  // conv3d_rows is a CPU driver's kernel.
  const bool shared = opt.useSharedMemory;
  const bool rows = !shared && cin4 <= kRowsMaxCin4 && w.w > 1;
  const bool half = opt.fp16Arithmetic && !rows;  // conv3d_gemm's fp16 twin; conv3d_rows has none
  const GemmTiles tiles = gemmTiles(cout4, *opt.device, shared, half);
  DispatchBuilder d(rows   ? vk::Shader::conv3d_rows
                    : half ? vk::Shader::conv3d_gemm_f16
                           : vk::Shader::conv3d_gemm,
                    node.name);
  specifyTiles(bindConvOperands(node, d), tiles)
      .spec({{"KD", w.d},
             {"KH", w.h},
             {"KW", w.w},
             {"S", attrs.params.stride},
             {"P", attrs.params.pad},
             {"ACT", static_cast<int>(attrs.act.kind)}});
  // rows: one invocation per TM voxels of an output row; gemm: per TM consecutive voxels.
  const int64_t tilesPerRow = ceilDiv(y.w, tiles.TM);
  const int64_t rowTiles = y.d * y.h * tilesPerRow;
  const int64_t mTiles = rows ? ceilDiv(rowTiles, tiles.LM) : ceilDiv(M, int64_t{tiles.LM} * tiles.TM);
  // Tiles beyond the device's x limit fold into z.
  d.tiledGroups(mTiles, ceilDiv(cout4, int64_t{tiles.LN} * tiles.TN4), y.n, *opt.device)
      .push({{"inD", x.d},
             {"inH", x.h},
             {"inW", x.w},
             {"outD", y.d},
             {"outH", y.h},
             {"outW", y.w},
             {"cout", y.c},
             {"cout4", cout4},
             {"alpha", attrs.act.alpha}});
  if (rows)
    d.spec({{"CIN4", cin4}}).push({{"tilesPerRow", tilesPerRow}, {"tiles", rowTiles}});
  else
    specifyShared(d, shared).push({{"cin4", cin4}, {"M", M}});
  k.dispatches.push_back(d.build());
  // 2 x MAC over every tap, padding included (PyTorch's convention, as conv2d counts).
  k.flops = 2.0 * static_cast<double>(y.numel()) * static_cast<double>(x.c * taps);
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::conv3d(TensorRef x, TensorRef weight, std::optional<TensorRef> bias, Conv3dParams params,
                        ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "conv3d");
  const ConvInputs in = convInputs(n, x, weight, bias);
  const Shape s = ops::inferConv3dShape(n, in.x, in.weight, in.bias ? &*in.bias : nullptr, params);
  return addNode(n, in.ids, Conv3dAttrs{params, act, bias.has_value()}, s);
}

}  // namespace cogstereo
