#version 450
// The elementwise parts of IGEV's ConvGRU over NC4HW4, with zr = cat[z, r] (2C channels,
// already through their sigmoids): reset r * h, or update ((1 - z) * h) + (z * q) in
// PyTorch's order. When C is a multiple of 4, r's texels are whole texels of zr; otherwise its
// lanes straddle texels and are fetched one by one. Padding lanes of the output are zero.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;  // output texels per invocation
layout(constant_id = 2) const bool UPDATE = false;     // false: r * h
layout(constant_id = 3) const bool ALIGNED = true;     // C % 4 == 0

TENSOR_IN(0, ZR);
TENSOR_IN(1, H);
TENSOR_IN(2, Q);  // bound to H for the reset gate
TENSOR_OUT(3, outData);

layout(push_constant) uniform Push {
  int total;     // texels of h
  int plane;     // height * width
  int c4;        // channel texels of h
  int channels;  // C
  int groupsX;   // the dispatch is folded into 2-D when it exceeds the x limit
} p;

vec4 fetchR(int n, int c4, int pixel) {
  const int zrC4 = (2 * p.channels + 3) / 4;
  if (ALIGNED) return LOAD4(ZR, (n * zrC4 + p.c4 + c4) * p.plane + pixel);
  vec4 r = vec4(0.0);
  for (int lane = 0; lane < 4; ++lane) {
    const int c = p.channels + 4 * c4 + lane;
    if (c >= 2 * p.channels) break;
    r[lane] = LOAD4(ZR, (n * zrC4 + c / 4) * p.plane + pixel)[c & 3];
  }
  return r;
}

void main() {
  const int groupSize = int(gl_WorkGroupSize.x);
  const int group = FOLDED_GROUP;
  const int first = group * groupSize * PER_INVOCATION + int(gl_LocalInvocationID.x);
  const int zrC4 = (2 * p.channels + 3) / 4;
  for (int k = 0; k < PER_INVOCATION; ++k) {
    const int i = first + k * groupSize;
    if (i >= p.total) return;
    const int pixel = i % p.plane;
    const int nc4 = i / p.plane;
    const int n = nc4 / p.c4, c4 = nc4 - n * p.c4;
    const vec4 h = LOAD4(H, i);
    vec4 result;
    if (UPDATE) {
      const vec4 z = LOAD4(ZR, (n * zrC4 + c4) * p.plane + pixel);
      const vec4 q = LOAD4(Q, i);
      result = (1.0 - z) * h + z * q;
    } else {
      result = fetchR(n, c4, pixel) * h;
    }
    // z's last texel (and r's, unaligned) may hold channels of the other gate in h's padding lanes.
    if (!ALIGNED && c4 == p.c4 - 1)
      result = mix(vec4(0.0), result, lessThan(ivec4(4 * c4) + ivec4(0, 1, 2, 3), ivec4(p.channels)));
    STORE4(outData, i, result);
  }
}
