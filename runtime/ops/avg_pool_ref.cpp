// Plain C++ reference of avg_pool2d (count_include_pad=True), in PyTorch's CPU order.
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceAvgPool2d(const HostTensor& x, int kernel, int stride, int pad) {
  const Shape& s = x.shape;
  const int64_t outH = (s.h + 2 * pad - kernel) / stride + 1, outW = (s.w + 2 * pad - kernel) / stride + 1;
  HostTensor y({s.n, s.c, outH, outW});
  const float divisor = static_cast<float>(kernel * kernel);
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c)
      for (int64_t oy = 0; oy < outH; ++oy)
        for (int64_t ox = 0; ox < outW; ++ox) {
          float sum = 0.0f;
          for (int64_t iy = oy * stride - pad; iy < oy * stride - pad + kernel; ++iy)
            for (int64_t ix = ox * stride - pad; ix < ox * stride - pad + kernel; ++ix)
              if (iy >= 0 && iy < s.h && ix >= 0 && ix < s.w) sum += x.at(n, c, iy, ix);
          y.at(n, c, oy, ox) = sum / divisor;
        }
  return y;
}

HostTensor referenceAvgPool2dNode(const ReferenceNode& r) {
  const auto& a = r.attrs<AvgPool2dAttrs>();
  return referenceAvgPool2d(r.in(0), a.kernel, a.stride, a.pad);
}

}  // namespace cogstereo::ops
