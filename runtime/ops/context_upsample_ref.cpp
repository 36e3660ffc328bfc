// Plain C++ reference of IGEV's context_upsample (softmax weights over a 3x3 window), and of
// RAFT-Stereo's convex upsampling, whose logits are first laid out at full resolution.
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

namespace {

// RAFT's mask {N, 9*f*f, h, w} as IGEV's full-resolution logits {N, 9, f*h, f*w}.
HostTensor convexLogits(const HostTensor& mask, int64_t h, int64_t w) {
  const Shape& s = mask.shape;
  const int64_t f = h / s.h;
  HostTensor out({s.n, 9, h, w});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t k = 0; k < 9; ++k)
      for (int64_t Y = 0; Y < h; ++Y)
        for (int64_t X = 0; X < w; ++X) out.at(n, k, Y, X) = mask.at(n, k * f * f + (Y % f) * f + X % f, Y / f, X / f);
  return out;
}

}  // namespace

HostTensor referenceContextUpsampleNode(const ReferenceNode& r) {
  const auto& a = r.attrs<ContextUpsampleAttrs>();
  if (!a.convex) return referenceContextUpsample(r.in(0), r.in(1), a.scale);
  return referenceContextUpsample(r.in(0), convexLogits(r.in(1), r.outShape().h, r.outShape().w), a.scale);
}

}  // namespace cogstereo::ops
