// Plain C++ reference of IGEV's all-pairs correlation (a bmm per image row, not scaled).
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceAllPairsCorrelation(const HostTensor& left, const HostTensor& right) {
  const Shape& s = left.shape;
  HostTensor out({s.n, s.w, s.h, s.w});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t y = 0; y < s.h; ++y)
      for (int64_t x1 = 0; x1 < s.w; ++x1)
        for (int64_t x2 = 0; x2 < s.w; ++x2) {
          float sum = 0.0f;
          for (int64_t c = 0; c < s.c; ++c) sum += left.at(n, c, y, x1) * right.at(n, c, y, x2);
          out.at(n, x2, y, x1) = sum;
        }
  return out;
}

HostTensor referenceAllPairsCorrelationNode(const ReferenceNode& r) {
  return referenceAllPairsCorrelation(r.in(0), r.in(1));
}

}  // namespace cogstereo::ops
