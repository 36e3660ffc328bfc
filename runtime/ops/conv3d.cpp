// Conv3d: shape inference and the implicit-GEMM plans (shaders/conv3d_gemm.comp, and
// shaders/conv3d_rows.comp for narrow inputs). Weights are re-laid out here, once, at compile.
#include <algorithm>
#include <iterator>

#include "cogstereo/error.hpp"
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
  checkIndexRange(node.name, "input", packedTexels(x));
  checkIndexRange(node.name, "output", packedTexels(y));
  checkIndexRange(node.name, "weight", taps * cin4 * 4 * cout4);

  NodeKernels k;
  k.prepared.push_back(packGemmWeights(graph.constants().at(node.inputs[1]), false, cin4, cout4));
  k.prepared.push_back(packBias(attrs.hasBias ? &graph.constants().at(node.inputs[2]) : nullptr, y.c));

  const GemmTiles tiles = gemmTiles(cout4, *opt.device);
  const bool rows = cin4 <= kRowsMaxCin4 && w.w > 1;
  const uint32_t spec[] = {tiles.LM, tiles.LN, tiles.TM, tiles.TN4,
                           static_cast<uint32_t>(w.d), static_cast<uint32_t>(w.h), static_cast<uint32_t>(w.w),
                           static_cast<uint32_t>(attrs.params.stride), static_cast<uint32_t>(attrs.params.pad),
                           static_cast<uint32_t>(attrs.act.kind)};
  KernelDispatch d;
  d.pipeline.spec.assign(std::begin(spec), std::end(spec));
  d.pipeline.bindings = {vk::BindingType::TexelBuffer, vk::BindingType::TexelBuffer, vk::BindingType::TexelBuffer,
                         vk::BindingType::StorageBuffer};
  d.bindings = {{KernelBinding::Source::Tensor, node.inputs[0], false},
                {KernelBinding::Source::Prepared, 0, false},
                {KernelBinding::Source::Prepared, 1, false},
                {KernelBinding::Source::Tensor, node.output, true}};
  // rows: one invocation per TM voxels of an output row; gemm: per TM consecutive voxels.
  const int64_t tilesPerRow = ceilDiv(y.w, tiles.TM);
  const int64_t rowTiles = y.d * y.h * tilesPerRow;
  const int64_t mTiles = rows ? ceilDiv(rowTiles, tiles.LM) : ceilDiv(M, int64_t{tiles.LM} * tiles.TM);
  // Tiles beyond the device's x limit fold into z.
  const int64_t zFold = ceilDiv(mTiles, opt.device->maxComputeWorkGroupCount[0]);
  d.groups[0] = static_cast<uint32_t>(ceilDiv(mTiles, zFold));
  d.groups[1] = static_cast<uint32_t>(ceilDiv(cout4, int64_t{tiles.LN} * tiles.TN4));
  d.groups[2] = static_cast<uint32_t>(y.n * zFold);
  checkGroups(node.name, d.groups, *opt.device);
  if (rows) {
    d.pipeline.shader = "conv3d_rows";
    d.pipeline.spec.push_back(static_cast<uint32_t>(cin4));
    d.push = {static_cast<uint32_t>(x.d), static_cast<uint32_t>(x.h), static_cast<uint32_t>(x.w),
              static_cast<uint32_t>(y.d), static_cast<uint32_t>(y.h), static_cast<uint32_t>(y.w),
              static_cast<uint32_t>(y.c), static_cast<uint32_t>(cout4), static_cast<uint32_t>(tilesPerRow),
              static_cast<uint32_t>(rowTiles), bitsOf(attrs.act.alpha), static_cast<uint32_t>(zFold)};
  } else {
    d.pipeline.shader = "conv3d_gemm";
    d.push = {static_cast<uint32_t>(x.d), static_cast<uint32_t>(x.h), static_cast<uint32_t>(x.w),
              static_cast<uint32_t>(cin4), static_cast<uint32_t>(y.d), static_cast<uint32_t>(y.h),
              static_cast<uint32_t>(y.w), static_cast<uint32_t>(y.c), static_cast<uint32_t>(cout4),
              static_cast<uint32_t>(M), bitsOf(attrs.act.alpha), static_cast<uint32_t>(zFold)};
  }
  d.pipeline.pushBytes = static_cast<uint32_t>(d.push.size() * 4);
  k.dispatches.push_back(std::move(d));
  // 2 x MAC over every tap, padding included (PyTorch's convention, as conv2d counts).
  k.flops = 2.0 * static_cast<double>(y.numel()) * static_cast<double>(x.c * taps);
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::conv3d(TensorRef x, TensorRef weight, std::optional<TensorRef> bias, Conv3dParams params,
                        ActivationSpec act, const std::string& name) {
  const std::string n = nodeName(name, "conv3d");
  const TensorInfo& wi = checked(weight, n);
  if (wi.kind != TensorKind::Constant)
    throw Error(ErrorKind::InvalidArgument, n + ": the weight must be a constant (it is laid out for the kernel at compile)");
  const TensorInfo* bi = bias ? &checked(*bias, n) : nullptr;
  if (bi && bi->kind != TensorKind::Constant) throw Error(ErrorKind::InvalidArgument, n + ": the bias must be a constant");
  const Shape s = ops::inferConv3dShape(n, checked(x, n).shape, wi.shape, bi ? &bi->shape : nullptr, params);
  std::vector<int> inputs = {x.id, weight.id};
  if (bias) inputs.push_back(bias->id);
  return addNode(n, std::move(inputs), Conv3dAttrs{params, act, bias.has_value()}, s);
}

}  // namespace cogstereo
