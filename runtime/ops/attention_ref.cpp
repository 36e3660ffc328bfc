// Plain C++ reference of attention: per (batch, head, query) the scores over all keys, their
// softmax and the weighted sum of v, all in double; only the output is rounded to float.
#include <algorithm>
#include <cmath>
#include <vector>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceAttention(const HostTensor& q, const HostTensor& k, const HostTensor& v, const AttentionParams& p) {
  const int64_t nq = q.shape.w, nk = k.shape.w, headDim = p.dim / p.heads;
  const double scale = p.scale != 0.0f ? p.scale : 1.0 / std::sqrt(static_cast<double>(headDim));
  HostTensor out(Shape{q.shape.n, p.dim, 1, nq});
  std::vector<double> weight(static_cast<size_t>(nk));
  for (int64_t b = 0; b < q.shape.n; ++b)
    for (int64_t h = 0; h < p.heads; ++h) {
      const int64_t c0 = h * headDim;
      for (int64_t n = 0; n < nq; ++n) {
        for (int64_t m = 0; m < nk; ++m) {
          double dot = 0.0;
          for (int64_t j = 0; j < headDim; ++j)
            dot += static_cast<double>(q.at(b, p.qOffset + c0 + j, 0, n)) * k.at(b, p.kOffset + c0 + j, 0, m);
          weight[static_cast<size_t>(m)] = dot * scale;
        }
        const double top = *std::max_element(weight.begin(), weight.end());
        double sum = 0.0;
        for (double& w : weight) sum += (w = std::exp(w - top));
        for (int64_t j = 0; j < headDim; ++j) {
          double acc = 0.0;
          for (int64_t m = 0; m < nk; ++m) acc += weight[static_cast<size_t>(m)] * v.at(b, p.vOffset + c0 + j, 0, m);
          out.at(b, c0 + j, 0, n) = static_cast<float>(acc / sum);
        }
      }
    }
  return out;
}

HostTensor referenceAttentionNode(const ReferenceNode& r) {
  return referenceAttention(r.in(0), r.in(1), r.in(2), r.attrs<AttentionAttrs>().params);
}

}  // namespace cogstereo::ops
