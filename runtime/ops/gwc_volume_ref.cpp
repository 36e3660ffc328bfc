// Plain C++ reference of IGEV's group-wise correlation volume (build_gwc_volume).
#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceGwcVolume(const HostTensor& left, const HostTensor& right, int groups, int disparities) {
  const Shape& s = left.shape;
  const int64_t perGroup = s.c / groups;
  Shape out{s.n, groups, s.h, s.w};
  out.d = disparities;
  HostTensor v(out);  // zero where x < z
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t g = 0; g < groups; ++g)
      for (int64_t z = 0; z < disparities; ++z)
        for (int64_t y = 0; y < s.h; ++y)
          for (int64_t x = z; x < s.w; ++x) {
            const int64_t c0 = g * perGroup;
            float sum =
                left.at(n, c0, y, x) * right.at(n, c0, y, x - z);  // the first product, not 0 + it (-0 stays -0)
            for (int64_t c = c0 + 1; c < c0 + perGroup; ++c) sum += left.at(n, c, y, x) * right.at(n, c, y, x - z);
            v.at(n, g, z, y, x) = sum / static_cast<float>(perGroup);
          }
  return v;
}

HostTensor referenceGwcVolumeNode(const ReferenceNode& r) {
  const auto& a = r.attrs<GwcVolumeAttrs>();
  return referenceGwcVolume(r.in(0), r.in(1), a.groups, a.disparities);
}

}  // namespace cogstereo::ops
