// Plain C++ reference of IGEV's context_upsample (softmax weights over a 3x3 window).
#include <algorithm>
#include <cmath>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceContextUpsample(const HostTensor& disp, const HostTensor& logits, float scale) {
  const Shape& s = disp.shape;
  const int64_t f = logits.shape.h / s.h;
  HostTensor y({s.n, 1, logits.shape.h, logits.shape.w});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t Y = 0; Y < y.shape.h; ++Y)
      for (int64_t X = 0; X < y.shape.w; ++X) {
        float m = logits.at(n, 0, Y, X);
        for (int k = 1; k < 9; ++k) m = std::max(m, logits.at(n, k, Y, X));
        float e[9], sum = 0.0f;
        for (int k = 0; k < 9; ++k) {
          e[k] = std::exp(logits.at(n, k, Y, X) - m);
          sum += e[k];
        }
        float acc = 0.0f;
        for (int k = 0; k < 9; ++k) {
          const int64_t sy = Y / f + k / 3 - 1, sx = X / f + k % 3 - 1;
          const bool inside = sy >= 0 && sy < s.h && sx >= 0 && sx < s.w;
          const float v = inside ? scale * disp.at(n, 0, sy, sx) : 0.0f;
          acc += v * (e[k] / sum);
        }
        y.at(n, 0, Y, X) = acc;
      }
  return y;
}

HostTensor referenceContextUpsampleNode(const ReferenceNode& r) {
  return referenceContextUpsample(r.in(0), r.in(1), r.attrs<ContextUpsampleAttrs>().scale);
}

}  // namespace cogstereo::ops
