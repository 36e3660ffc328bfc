#version 450
// LU-KSS's global non-anchor fit, first level: per chunk of CHUNK pixels, the sums of s and t
// over its anchors in pixel order and their count -> (sum s, sum t, count, 0). One invocation
// per chunk; lukss_mean_total adds the chunks in order, so the mean has one fixed order.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int CHUNK = 256;

TENSOR_IN_F32(0, Fit);  // lukss_fit_anchor's (s, t, anchor, 0)
TENSOR_OUT_F32(1, partial);

layout(push_constant) uniform Push {
  int pixels;
  int chunks;
} p;

void main() {
  const int chunk = int(gl_GlobalInvocationID.x);
  if (chunk >= p.chunks) return;
  precise float s = 0.0, t = 0.0;
  float count = 0.0;
  const int end = min(p.pixels, (chunk + 1) * CHUNK);
  for (int q = chunk * CHUNK; q < end; ++q) {
    const vec4 f = LOAD4_F32(Fit, q);
    if (f.z != 0.0) {
      s += f.x;
      t += f.y;
      count += 1.0;
    }
  }
  STORE4_F32(partial, chunk, vec4(s, t, count, 0.0));
}
