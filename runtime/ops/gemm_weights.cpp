#include "ops/gemm_weights.hpp"

#include <algorithm>

#include "ops/dispatch_limits.hpp"
#include "ops/layout.hpp"

namespace cogstereo::ops {

std::vector<float> packGemmWeights(const HostTensor& w, bool transposed, int64_t cin4, int64_t cout4) {
  const int64_t taps = w.shape.d * w.shape.h * w.shape.w;
  std::vector<float> out(static_cast<size_t>(taps * cin4 * 4 * cout4 * 4), 0.0f);
  for (int64_t a = 0; a < w.shape.n; ++a)
    for (int64_t b = 0; b < w.shape.c; ++b) {
      const int64_t co = transposed ? b : a, ci = transposed ? a : b;
      for (int64_t t = 0; t < taps; ++t)
        out[static_cast<size_t>(((t * cin4 * 4 + ci) * cout4) * 4 + co)] =
            w.data[static_cast<size_t>((a * w.shape.c + b) * taps + t)];
    }
  return out;
}

std::vector<float> packBias(const HostTensor* bias, int64_t cout) {
  std::vector<float> out(static_cast<size_t>(ceilDiv(cout, 4) * 4), 0.0f);
  if (bias) std::copy(bias->data.begin(), bias->data.end(), out.begin());
  return out;
}

NodeKernels gemmConvConstants(const Graph& graph, const Graph::Node& node, bool transposed, bool hasBias) {
  const HostTensor& w = graph.constants().at(node.inputs[1]);
  const int64_t cin4 = channels4(graph.tensors()[node.inputs[0]].shape);
  const Shape y = graph.tensors()[node.output].shape;
  const int64_t cout4 = channels4(y), taps = w.shape.d * w.shape.h * w.shape.w;
  checkIndexRange(node.name, "weight", taps * cin4 * 4 * cout4);
  NodeKernels k;
  k.prepared.push_back({std::string(transposed ? "gemm-transposed:" : "gemm:") + std::to_string(node.inputs[1]) + ":" +
                            std::to_string(cin4) + ":" + std::to_string(cout4),
                        [&w, transposed, cin4, cout4] { return packGemmWeights(w, transposed, cin4, cout4); }});
  k.prepared.push_back(preparedValue(packBias(hasBias ? &graph.constants().at(node.inputs[2]) : nullptr, y.c)));
  return k;
}

DispatchBuilder& bindConvOperands(const Graph::Node& node, DispatchBuilder& d) {
  return d.read(tensor(node.inputs[0])).read(prepared(0)).read(prepared(1)).write(tensor(node.output));
}

int64_t transposedTapsUsed(int64_t in, int64_t out, int64_t taps, int64_t stride, int64_t pad) {
  int64_t n = 0;
  for (int64_t t = 0; t < taps; ++t)
    for (int64_t i = 0; i < in; ++i) {
      const int64_t o = i * stride - pad + t;
      n += o >= 0 && o < out;
    }
  return n;
}

}  // namespace cogstereo::ops
