// Plain C++ reference of ConvTranspose2d in gather form: each output sums the taps that reach
// it (y = iy * stride - pad + ky), ky ascending, kx ascending, then input channels; then + bias,
// then activation. That is the GPU kernel's order, so lavapipe matches it bit for bit.
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceConvTranspose2d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias,
                                    const ConvTranspose2dParams& p, const ActivationSpec& act) {
  const Shape& xs = x.shape;
  const Shape& ws = weight.shape;  // {Cin, Cout, KH, KW}
  const int64_t oh = (xs.h - 1) * p.strideH - 2 * p.padH + ws.h + p.outputPadH;
  const int64_t ow = (xs.w - 1) * p.strideW - 2 * p.padW + ws.w + p.outputPadW;
  HostTensor y(Shape{xs.n, ws.c, oh, ow});
  // The input index a tap comes from, or -1 when no input pixel lands there.
  auto source = [](int64_t out, int64_t k, int64_t stride, int64_t pad, int64_t in) -> int64_t {
    const int64_t t = out + pad - k;
    if (t < 0 || t % stride) return -1;
    return t / stride < in ? t / stride : -1;
  };
  for (int64_t n = 0; n < xs.n; ++n)
    for (int64_t co = 0; co < ws.c; ++co)
      for (int64_t oy = 0; oy < oh; ++oy)
        for (int64_t ox = 0; ox < ow; ++ox) {
          float acc = 0.0f;
          for (int64_t ky = 0; ky < ws.h; ++ky) {
            const int64_t iy = source(oy, ky, p.strideH, p.padH, xs.h);
            if (iy < 0) continue;
            for (int64_t kx = 0; kx < ws.w; ++kx) {
              const int64_t ix = source(ox, kx, p.strideW, p.padW, xs.w);
              if (ix < 0) continue;
              for (int64_t ci = 0; ci < xs.c; ++ci) acc = acc + x.at(n, ci, iy, ix) * weight.at(ci, co, ky, kx);
            }
          }
          if (bias) acc = acc + bias->data[static_cast<size_t>(co)];
          y.at(n, co, oy, ox) = referenceActivate(acc, act);
        }
  return y;
}

HostTensor referenceConvTranspose2dNode(const ReferenceNode& r) {
  const auto& a = r.attrs<ConvTranspose2dAttrs>();
  return referenceConvTranspose2d(r.in(0), r.in(1), a.hasBias ? &r.in(2) : nullptr, a.params, a.act);
}

}  // namespace cogstereo::ops
