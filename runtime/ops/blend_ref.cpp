// Plain C++ reference of blend: (a * w) + (b * (1 - w)), each product and the difference rounded
// to fp32 on its own, as PyTorch evaluates `a * w + b * (1 - w)`.
#include "ops/op_table.hpp"

namespace cogstereo::ops {

HostTensor referenceBlendNode(const ReferenceNode& r) {
  const HostTensor &a = r.in(0), &b = r.in(1), &w = r.in(2);
  const Shape& s = a.shape;
  HostTensor y(s);
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c)
      for (int64_t py = 0; py < s.h; ++py)
        for (int64_t px = 0; px < s.w; ++px) {
          const float wv = w.at(n, w.shape.c == 1 ? 0 : c, py, px);
          y.at(n, c, py, px) = a.at(n, c, py, px) * wv + b.at(n, c, py, px) * (1.0f - wv);
        }
  return y;
}

}  // namespace cogstereo::ops
