// Plain C++ reference of InstanceNorm2d (affine=False): statistics in double, two passes,
// the normalised value rounded once, then the activation in float as the kernel applies it.
#include <cmath>

#include "ops/op_table.hpp"
#include "ops/reference.hpp"

namespace cogstereo::ops {

HostTensor referenceInstanceNorm(const HostTensor& x, float eps, const ActivationSpec& act) {
  const Shape& s = x.shape;
  const int64_t plane = s.h * s.w;
  HostTensor y(s);
  for (int64_t nc = 0; nc < s.n * s.c; ++nc) {
    const float* in = &x.data[static_cast<size_t>(nc * plane)];
    float* out = &y.data[static_cast<size_t>(nc * plane)];
    double sum = 0.0;
    for (int64_t i = 0; i < plane; ++i) sum += in[i];
    const double mean = sum / static_cast<double>(plane);
    double sq = 0.0;
    for (int64_t i = 0; i < plane; ++i) sq += (in[i] - mean) * (in[i] - mean);
    const double rstd = 1.0 / std::sqrt(sq / static_cast<double>(plane) + static_cast<double>(eps));
    for (int64_t i = 0; i < plane; ++i) out[i] = referenceActivate(static_cast<float>((in[i] - mean) * rstd), act);
  }
  return y;
}

HostTensor referenceInstanceNormNode(const ReferenceNode& r) {
  const auto& a = r.attrs<InstanceNormAttrs>();
  return referenceInstanceNorm(r.in(0), a.eps, a.act);
}

}  // namespace cogstereo::ops
