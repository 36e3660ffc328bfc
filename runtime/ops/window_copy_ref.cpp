// Plain C++ references of replicate padding and cropping.
#include <algorithm>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referencePad(const HostTensor& x, int top, int bottom, int left, int right) {
  const Shape& s = x.shape;
  HostTensor y({s.n, s.c, s.h + top + bottom, s.w + left + right});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c)
      for (int64_t py = 0; py < y.shape.h; ++py)
        for (int64_t px = 0; px < y.shape.w; ++px)
          y.at(n, c, py, px) =
              x.at(n, c, std::clamp<int64_t>(py - top, 0, s.h - 1), std::clamp<int64_t>(px - left, 0, s.w - 1));
  return y;
}

HostTensor referenceCrop(const HostTensor& x, int top, int left, int64_t h, int64_t w) {
  const Shape& s = x.shape;
  HostTensor y({s.n, s.c, h, w});
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c)
      for (int64_t py = 0; py < h; ++py)
        for (int64_t px = 0; px < w; ++px) y.at(n, c, py, px) = x.at(n, c, top + py, left + px);
  return y;
}

HostTensor referencePadNode(const ReferenceNode& r) {
  const auto& a = r.attrs<PadAttrs>();
  return referencePad(r.in(0), a.top, a.bottom, a.left, a.right);
}

HostTensor referenceCropNode(const ReferenceNode& r) {
  const auto& a = r.attrs<CropAttrs>();
  return referenceCrop(r.in(0), a.top, a.left, r.outShape().h, r.outShape().w);
}

}  // namespace cogstereo::ops
