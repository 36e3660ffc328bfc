// Plain C++ references of the ConvGRU gates, zr = cat[z, r] along channels.
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceGruReset(const HostTensor& zr, const HostTensor& h) {
  HostTensor y(h.shape);
  const Shape& s = h.shape;
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c)
      for (int64_t py = 0; py < s.h; ++py)
        for (int64_t px = 0; px < s.w; ++px) y.at(n, c, py, px) = zr.at(n, s.c + c, py, px) * h.at(n, c, py, px);
  return y;
}

HostTensor referenceGruUpdate(const HostTensor& h, const HostTensor& zr, const HostTensor& q) {
  HostTensor y(h.shape);
  const Shape& s = h.shape;
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c)
      for (int64_t py = 0; py < s.h; ++py)
        for (int64_t px = 0; px < s.w; ++px) {
          const float z = zr.at(n, c, py, px);
          y.at(n, c, py, px) = (1.0f - z) * h.at(n, c, py, px) + z * q.at(n, c, py, px);
        }
  return y;
}

HostTensor referenceGruResetNode(const ReferenceNode& r) { return referenceGruReset(r.in(0), r.in(1)); }

HostTensor referenceGruUpdateNode(const ReferenceNode& r) { return referenceGruUpdate(r.in(0), r.in(1), r.in(2)); }

}  // namespace cogstereo::ops
