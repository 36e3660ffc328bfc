// Plain C++ reference of Conv3d: direct loops, summing kz, ky, kx, then the input channels.
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceConv3d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias, const Conv3dParams& p,
                           const ActivationSpec& act) {
  const Shape& xs = x.shape;
  const Shape& ws = weight.shape;  // {Cout, Cin, KH, KW}, d = KD
  auto outSize = [&](int64_t in, int64_t k) { return (in + 2 * p.pad - k) / p.stride + 1; };
  Shape ys{xs.n, ws.n, outSize(xs.h, ws.h), outSize(xs.w, ws.w)};
  ys.d = outSize(xs.d, ws.d);
  HostTensor y(ys);
  for (int64_t n = 0; n < xs.n; ++n)
    for (int64_t co = 0; co < ws.n; ++co)
      for (int64_t oz = 0; oz < ys.d; ++oz)
        for (int64_t oy = 0; oy < ys.h; ++oy)
          for (int64_t ox = 0; ox < ys.w; ++ox) {
            float acc = 0.0f;
            for (int64_t kz = 0; kz < ws.d; ++kz) {
              const int64_t iz = oz * p.stride - p.pad + kz;
              if (iz < 0 || iz >= xs.d) continue;
              for (int64_t ky = 0; ky < ws.h; ++ky) {
                const int64_t iy = oy * p.stride - p.pad + ky;
                if (iy < 0 || iy >= xs.h) continue;
                for (int64_t kx = 0; kx < ws.w; ++kx) {
                  const int64_t ix = ox * p.stride - p.pad + kx;
                  if (ix < 0 || ix >= xs.w) continue;
                  for (int64_t ci = 0; ci < xs.c; ++ci)
                    acc = acc + x.at(n, ci, iz, iy, ix) * weight.at(co, ci, kz, ky, kx);
                }
              }
            }
            if (bias) acc = acc + bias->data[static_cast<size_t>(co)];
            y.at(n, co, oz, oy, ox) = referenceActivate(acc, act);
          }
  return y;
}

HostTensor referenceConv3dNode(const ReferenceNode& r) {
  const auto& a = r.attrs<Conv3dAttrs>();
  return referenceConv3d(r.in(0), r.in(1), a.hasBias ? &r.in(2) : nullptr, a.params, a.act);
}

}  // namespace cogstereo::ops
