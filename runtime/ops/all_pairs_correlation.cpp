// All-pairs 1-D correlation as a batched GEMM (shaders/all_pairs_correlation.comp): per image
// row, (W x C) @ (C x W), register-blocked like the convolution GEMM.
#include "cogstereo/error.hpp"
#include "ops/dispatch_builder.hpp"
#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"
#include "ops/op_table.hpp"
#include "ops/ops.hpp"

namespace cogstereo::ops {

namespace {
constexpr uint32_t kLocalSize = 64;
// Outputs per invocation: 8 left pixels x 4 texels (16) of right pixels, as in conv_gemm.
constexpr int64_t kTileM = 8;
constexpr int64_t kTileN4 = 4;
}  // namespace

NodeKernels planAllPairsCorrelation(const Graph& graph, const Graph::Node& node, const PlanOptions& options) {
  const Shape in = graph.tensors()[node.inputs[0]].shape;
  const Shape out = graph.tensors()[node.output].shape;
  const int64_t w4 = channels4(out);
  const int64_t mTiles = ceilDiv(in.w, kTileM), nTiles = ceilDiv(w4, kTileN4);
  const int64_t invocations = in.n * in.h * nTiles * mTiles;

  NodeKernels k;
  k.dispatches.push_back(DispatchBuilder(vk::Shader::all_pairs_correlation, node.name)
                             .spec({{"TM", kTileM}, {"TN4", kTileN4}})
                             .push({{"total", invocations},
                                    {"W", in.w},
                                    {"H", in.h},
                                    {"c4s", channels4(in)},
                                    {"w4s", w4},
                                    {"mTiles", mTiles},
                                    {"nTiles", nTiles}})
                             .read(tensor(node.inputs[0]))
                             .read(tensor(node.inputs[1]))
                             .write(tensor(node.output))
                             .invocations(invocations, kLocalSize, *options.device)
                             .build());
  k.flops = 2.0 * static_cast<double>(in.c) * static_cast<double>(in.w * in.w * in.h * in.n);
  return k;
}

}  // namespace cogstereo::ops

namespace cogstereo {

TensorRef Graph::allPairsCorrelation(TensorRef left, TensorRef right, const std::string& name) {
  const std::string n = nodeName(name, "all_pairs_correlation");
  const Shape l = checked(left, n).shape, r = checked(right, n).shape;
  if (!(l == r))
    throw Error(ErrorKind::InvalidArgument,
                n + ": left " + l.str() + " and right " + r.str() + " must have the same shape");
  return addNode(n, {left.id, right.id}, AllPairsCorrelationAttrs{}, Shape{l.n, l.w, l.h, l.w});
}

}  // namespace cogstereo
