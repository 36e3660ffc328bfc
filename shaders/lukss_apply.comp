#version 450
// LU-KSS's aligned disparity s * d_new + t per pixel, (s, t) from lukss_fit {1, 2, H, W}.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;

TENSOR_IN_F32(0, DNew);
TENSOR_IN_F32(1, Fit);
TENSOR_OUT_F32(2, y);

layout(push_constant) uniform Push {
  int pixels;
  int groupsX;
} p;

void main() {
  const int i = FOLDED_INVOCATION;
  if (i >= p.pixels) return;
  const vec4 f = LOAD4_F32(Fit, i);
  precise const float v = f.x * LOAD4_F32(DNew, i).x + f.y;
  STORE4_F32(y, i, vec4(v, 0.0, 0.0, 0.0));
}
