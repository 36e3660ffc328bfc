#pragma once
// NC4HW4: channels packed by 4 so a texel (vec4) holds 4 channels of one pixel; the channel
// count is padded to a multiple of 4 with zeros. Index of channel c at (n, y, x):
//   texel ((n * C4 + c / 4) * H + y) * W + x, lane c % 4.
// A volume is NC4DHW4, the same with D * H rows in place of H: texel
//   (((n * C4 + c / 4) * D + z) * H + y) * W + x.
#include <cstdint>

#include "cogstereo/tensor.hpp"

namespace cogstereo::ops {

inline int64_t ceilDiv(int64_t a, int64_t b) { return (a + b - 1) / b; }
inline int64_t channels4(const Shape& s) { return ceilDiv(s.c, 4); }
inline int64_t packedTexels(const Shape& s) { return s.n * channels4(s) * s.d * s.h * s.w; }
inline int64_t packedBytes(const Shape& s) { return packedTexels(s) * 16; }

void packNC4HW4(const HostTensor& t, float* dst);  // writes packedTexels * 4 floats, pads zero
HostTensor unpackNC4HW4(const float* src, const Shape& shape);

}  // namespace cogstereo::ops
