#version 450
// IGEV's initial disparity from a one-channel NC4DHW4 volume of logits {N, 1, D, H, W}:
// p = softmax over z (max subtracted), disparity = sum_z p_z * z, to an NC4HW4 {N, 1, H, W}
// (lane 0; the padding lanes are written zero). One invocation per pixel, three passes over
// its D logits in z order: the maximum, the sum of exponentials, the weighted sum.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;

TENSOR_IN(0, Logits);
TENSOR_OUT_F32(1, y);

layout(push_constant) uniform Push {
  int total;  // pixels, n * h * w
  int plane;  // h * w
  int D;
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int i = FOLDED_INVOCATION;
  if (i >= p.total) return;
  const int n = i / p.plane;
  const int base = n * p.D * p.plane + (i - n * p.plane);
  float m = LOAD4(Logits, base).x;
  for (int z = 1; z < p.D; ++z) m = max(m, LOAD4(Logits, base + z * p.plane).x);
  float sum = 0.0;
  for (int z = 0; z < p.D; ++z) sum += exp(LOAD4(Logits, base + z * p.plane).x - m);
  float disparity = 0.0;
  for (int z = 0; z < p.D; ++z) disparity += exp(LOAD4(Logits, base + z * p.plane).x - m) / sum * float(z);
  STORE4_F32(y, i, vec4(disparity, 0.0, 0.0, 0.0));
}
