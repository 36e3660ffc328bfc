// Plain C++ reference of Resize, bit-identical to PyTorch 1.13's CPU upsample_bilinear2d
// (align_corners=True) and upsample_nearest2d, checked with weights/tools/resize_digests.py.
// PyTorch takes one of two bilinear kernels by memory layout, and the reference follows both:
//  * C > 1 (NCHW-contiguous): fp32, t = fma(a, wx0, b * wx1) per row, then fma(t0, wy0, t1 * wy1);
//  * C == 1 (also channels-last-contiguous, so the channels-last kernel runs): the four weights
//    are fp32 products wy * wx, summed with the pixels in double and rounded once.
#include <cmath>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"
#include "ops/resize_taps.hpp"

namespace cogstereo::ops {

namespace {
float blendChannelsFirst(float a, float b, float c, float d, const ResizeTap& ty, const ResizeTap& tx) {
  const float t0 = std::fma(a, tx.w0, b * tx.w1);
  const float t1 = std::fma(c, tx.w0, d * tx.w1);
  return std::fma(t0, ty.w0, t1 * ty.w1);
}

float blendChannelsLast(float a, float b, float c, float d, const ResizeTap& ty, const ResizeTap& tx) {
  const double w00 = ty.w0 * tx.w0, w01 = ty.w0 * tx.w1, w10 = ty.w1 * tx.w0, w11 = ty.w1 * tx.w1;
  return static_cast<float>(w00 * a + w01 * b + w10 * c + w11 * d);
}
}  // namespace

HostTensor referenceResize(const HostTensor& x, int64_t outH, int64_t outW, ResizeMode mode) {
  const Shape& s = x.shape;
  const std::vector<ResizeTap> rows = resizeTaps(s.h, outH, mode), cols = resizeTaps(s.w, outW, mode);
  HostTensor y(Shape{s.n, s.c, outH, outW});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c)
      for (int64_t oy = 0; oy < outH; ++oy)
        for (int64_t ox = 0; ox < outW; ++ox) {
          const ResizeTap& ty = rows[static_cast<size_t>(oy)];
          const ResizeTap& tx = cols[static_cast<size_t>(ox)];
          if (mode == ResizeMode::Nearest) {
            y.at(n, c, oy, ox) = x.at(n, c, ty.i0, tx.i0);
            continue;
          }
          const float a = x.at(n, c, ty.i0, tx.i0), b = x.at(n, c, ty.i0, tx.i1);
          const float cc = x.at(n, c, ty.i1, tx.i0), d = x.at(n, c, ty.i1, tx.i1);
          y.at(n, c, oy, ox) =
              s.c == 1 ? blendChannelsLast(a, b, cc, d, ty, tx) : blendChannelsFirst(a, b, cc, d, ty, tx);
        }
  return y;
}

HostTensor referenceResizeNode(const ReferenceNode& r) {
  return referenceResize(r.in(0), r.outShape().h, r.outShape().w, r.attrs<ResizeAttrs>().mode);
}

}  // namespace cogstereo::ops
