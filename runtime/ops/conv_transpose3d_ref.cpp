// Plain C++ reference of ConvTranspose3d in gather form: each output sums the taps that reach
// it (z = iz * stride - pad + kz), kz, ky, kx ascending, then input channels; then + bias, then
// activation. That is the GPU kernel's order, so lavapipe matches it bit for bit.
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceConvTranspose3d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias,
                                    const Conv3dParams& p, const ActivationSpec& act) {
  const Shape& xs = x.shape;
  const Shape& ws = weight.shape;  // {Cin, Cout, KH, KW}, d = KD
  auto outSize = [&](int64_t in, int64_t k) { return (in - 1) * p.stride - 2 * p.pad + k; };
  Shape ys{xs.n, ws.c, outSize(xs.h, ws.h), outSize(xs.w, ws.w)};
  ys.d = outSize(xs.d, ws.d);
  HostTensor y(ys);
  // The input index a tap comes from, or -1 when no input lands there.
  auto source = [&](int64_t out, int64_t k, int64_t in) -> int64_t {
    const int64_t t = out + p.pad - k;
    if (t < 0 || t % p.stride) return -1;
    return t / p.stride < in ? t / p.stride : -1;
  };
  for (int64_t n = 0; n < xs.n; ++n)
    for (int64_t co = 0; co < ws.c; ++co)
      for (int64_t oz = 0; oz < ys.d; ++oz)
        for (int64_t oy = 0; oy < ys.h; ++oy)
          for (int64_t ox = 0; ox < ys.w; ++ox) {
            float acc = 0.0f;
            for (int64_t kz = 0; kz < ws.d; ++kz) {
              const int64_t iz = source(oz, kz, xs.d);
              if (iz < 0) continue;
              for (int64_t ky = 0; ky < ws.h; ++ky) {
                const int64_t iy = source(oy, ky, xs.h);
                if (iy < 0) continue;
                for (int64_t kx = 0; kx < ws.w; ++kx) {
                  const int64_t ix = source(ox, kx, xs.w);
                  if (ix < 0) continue;
                  for (int64_t ci = 0; ci < xs.c; ++ci)
                    acc = acc + x.at(n, ci, iz, iy, ix) * weight.at(ci, co, kz, ky, kx);
                }
              }
            }
            if (bias) acc = acc + bias->data[static_cast<size_t>(co)];
            y.at(n, co, oz, oy, ox) = referenceActivate(acc, act);
          }
  return y;
}

HostTensor referenceConvTranspose3dNode(const ReferenceNode& r) {
  const auto& a = r.attrs<ConvTranspose3dAttrs>();
  return referenceConvTranspose3d(r.in(0), r.in(1), a.hasBias ? &r.in(2) : nullptr, a.params, a.act);
}

}  // namespace cogstereo::ops
