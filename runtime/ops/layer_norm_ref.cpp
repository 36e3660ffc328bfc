// Plain C++ reference of LayerNorm: statistics in double, two passes, then rounded once.
#include <cmath>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceLayerNorm(const HostTensor& x, const HostTensor& gamma, const HostTensor& beta, float eps) {
  const Shape& s = x.shape;
  HostTensor y(s);
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t h = 0; h < s.h; ++h)
      for (int64_t w = 0; w < s.w; ++w) {
        double sum = 0.0;
        for (int64_t c = 0; c < s.c; ++c) sum += x.at(n, c, h, w);
        const double mean = sum / static_cast<double>(s.c);
        double sq = 0.0;
        for (int64_t c = 0; c < s.c; ++c) {
          const double d = x.at(n, c, h, w) - mean;
          sq += d * d;
        }
        const double rstd = 1.0 / std::sqrt(sq / static_cast<double>(s.c) + static_cast<double>(eps));
        for (int64_t c = 0; c < s.c; ++c) {
          const double g = gamma.data[static_cast<size_t>(c)], b = beta.data[static_cast<size_t>(c)];
          y.at(n, c, h, w) = static_cast<float>((x.at(n, c, h, w) - mean) * rstd * g + b);
        }
      }
  return y;
}

HostTensor referenceLayerNormNode(const ReferenceNode& r) {
  return referenceLayerNorm(r.in(0), r.in(1), r.in(2), r.attrs<LayerNormAttrs>().eps);
}

}  // namespace cogstereo::ops
