#version 450
// The mean or max of an NC4HW4 tensor over H and W (SPATIAL: one invocation per output texel,
// the 4 channels of one plane, every pixel in row order) or over C (one invocation per pixel,
// channels from 0). Means sum in that order and divide by the count once, as the C++ reference.
// One invocation reads a whole plane or column: these run once per frame on maps of a few
// thousand pixels (Selective-IGEV's attentions), where a split reduction would cost more
// dispatches than it saves, and a sequential sum is deterministic on every driver.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool SPATIAL = true;  // over H and W; else over the channels
layout(constant_id = 2) const bool MAX = false;     // the maximum; else the mean

TENSOR_IN(0, X);
TENSOR_OUT(1, y);

layout(push_constant) uniform Push {
  int total;  // output texels (SPATIAL: N * C4) or pixels (N * H * W)
  int H, W, C;
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int i = FOLDED_INVOCATION;
  if (i >= p.total) return;
  const int plane = p.H * p.W;
  if (SPATIAL) {
    // Padding lanes read zero and give zero, as the output's must be.
    vec4 acc = LOAD4(X, i * plane);
    for (int k = 1; k < plane; ++k) {
      const vec4 v = LOAD4(X, i * plane + k);
      acc = MAX ? max(acc, v) : acc + v;
    }
    STORE4(y, i, MAX ? acc : acc / float(plane));
    return;
  }
  const int n = i / plane, pixel = i - n * plane;
  const int c4s = (p.C + 3) / 4;
  float acc = LOAD4(X, n * c4s * plane + pixel).x;
  for (int c = 1; c < p.C; ++c) {
    const float v = LOAD4(X, (n * c4s + c / 4) * plane + pixel)[c % 4];
    acc = MAX ? max(acc, v) : acc + v;
  }
  STORE4(y, i, vec4(MAX ? acc : acc / float(p.C), 0.0, 0.0, 0.0));
}
