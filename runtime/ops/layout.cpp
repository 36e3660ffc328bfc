#include "ops/layout.hpp"

#include <cstring>

namespace cogstereo::ops {

void packNC4HW4(const HostTensor& t, float* dst) {
  const Shape& s = t.shape;
  const int64_t c4 = channels4(s), plane = s.d * s.h * s.w;
  std::memset(dst, 0, static_cast<size_t>(packedTexels(s)) * 16);
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c) {
      const float* src = &t.data[static_cast<size_t>((n * s.c + c) * plane)];
      float* out = dst + ((n * c4 + c / 4) * plane) * 4 + c % 4;
      for (int64_t i = 0; i < plane; ++i) out[i * 4] = src[i];
    }
}

HostTensor unpackNC4HW4(const float* src, const Shape& s) {
  HostTensor t(s);
  const int64_t c4 = channels4(s), plane = s.d * s.h * s.w;
  for (int64_t n = 0; n < s.n; ++n)
    for (int64_t c = 0; c < s.c; ++c) {
      const float* in = src + ((n * c4 + c / 4) * plane) * 4 + c % 4;
      float* out = &t.data[static_cast<size_t>((n * s.c + c) * plane)];
      for (int64_t i = 0; i < plane; ++i) out[i] = in[i * 4];
    }
  return t;
}

}  // namespace cogstereo::ops
