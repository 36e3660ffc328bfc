// Plain C++ reference of Conv2d: direct loops, summing ky, kx, then the group's channels;
// then bias, residual (conv2dAdd) and activation.
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

namespace {

template <typename Acc>
HostTensor conv2d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias, const Conv2dParams& p,
                  const ActivationSpec& act, const HostTensor* residual, int residualOffset) {
  const Shape& xs = x.shape;
  const Shape& ws = weight.shape;
  const int64_t oh = (xs.h + 2 * p.padH - p.dilationH * (ws.h - 1) - 1) / p.strideH + 1;
  const int64_t ow = (xs.w + 2 * p.padW - p.dilationW * (ws.w - 1) - 1) / p.strideW + 1;
  const int64_t cinG = xs.c / p.groups, coutG = ws.n / p.groups;
  HostTensor y(Shape{xs.n, ws.n, oh, ow});
  for (int64_t n = 0; n < xs.n; ++n)
    for (int64_t co = 0; co < ws.n; ++co) {
      const int64_t c0 = (co / coutG) * cinG;
      for (int64_t oy = 0; oy < oh; ++oy)
        for (int64_t ox = 0; ox < ow; ++ox) {
          Acc acc = 0;
          for (int64_t ky = 0; ky < ws.h; ++ky) {
            const int64_t iy = oy * p.strideH - p.padH + ky * p.dilationH;
            if (iy < 0 || iy >= xs.h) continue;
            for (int64_t kx = 0; kx < ws.w; ++kx) {
              const int64_t ix = ox * p.strideW - p.padW + kx * p.dilationW;
              if (ix < 0 || ix >= xs.w) continue;
              for (int64_t ci = 0; ci < cinG; ++ci)
                acc = acc + Acc(x.at(n, c0 + ci, iy, ix)) * Acc(weight.at(co, ci, ky, kx));
            }
          }
          if (bias) acc = acc + bias->data[static_cast<size_t>(co)];
          if (residual) acc = acc + residual->at(n, residualOffset + co, oy, ox);
          y.at(n, co, oy, ox) = referenceActivate(static_cast<float>(acc), act);
        }
    }
  return y;
}

}  // namespace

HostTensor referenceConv2d(const HostTensor& x, const HostTensor& weight, const HostTensor* bias, const Conv2dParams& p,
                           const ActivationSpec& act, const HostTensor* residual, int residualOffset) {
  return conv2d<float>(x, weight, bias, p, act, residual, residualOffset);
}

HostTensor referenceConv2dInDouble(const HostTensor& x, const HostTensor& weight, const HostTensor* bias,
                                   const Conv2dParams& p, const ActivationSpec& act, const HostTensor* residual,
                                   int residualOffset) {
  return conv2d<double>(x, weight, bias, p, act, residual, residualOffset);
}

HostTensor referenceConv2dNode(const ReferenceNode& r) {
  const auto& a = r.attrs<Conv2dAttrs>();
  return referenceConv2d(r.in(0), r.in(1), a.hasBias ? &r.in(2) : nullptr, a.params, a.act,
                         a.hasResidual ? &r.in(r.inputCount() - 1) : nullptr, a.residualOffset);
}

}  // namespace cogstereo::ops
