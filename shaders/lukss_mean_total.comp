#version 450
// LU-KSS's global non-anchor fit, second level, one invocation: the chunks' sums added in
// chunk order, then (sum s / count, sum t / count), or (1, 0) when there is no anchor at all.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
layout(local_size_x = 1) in;

TENSOR_IN_F32(0, Partial);
TENSOR_OUT_F32(1, mean);

layout(push_constant) uniform Push {
  int chunks;
} p;

void main() {
  precise float s = 0.0, t = 0.0;
  float count = 0.0;
  for (int c = 0; c < p.chunks; ++c) {
    const vec4 v = LOAD4_F32(Partial, c);
    s += v.x;
    t += v.y;
    count += v.z;
  }
  STORE4_F32(mean, 0, count > 0.0 ? vec4(s / count, t / count, count, 0.0) : vec4(1.0, 0.0, 0.0, 0.0));
}
