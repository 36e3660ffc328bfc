#version 450
// depthToChannels: a one-channel volume {N, 1, D, H, W} (NC4DHW4: lane 0 of plane d is the
// value) as an image {N, D, H, W} (NC4HW4: lane l of channel texel c4 is depth 4 * c4 + l),
// zero in the padding lanes of the last texel.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;

TENSOR_IN(0, X);  // volume
TENSOR_OUT(1, y);

layout(push_constant) uniform Push {
  int total;      // output texels
  int depth;      // D, the output's channels
  int channels4;  // ceil(D / 4)
  int plane;      // H * W
  int groupsX;
} p;

void main() {
  const int i = FOLDED_INVOCATION;
  if (i >= p.total) return;
  const int pixel = i % p.plane;
  const int c4 = (i / p.plane) % p.channels4;
  const int n = i / (p.plane * p.channels4);
  vec4 v = vec4(0.0);
  for (int lane = 0; lane < 4; ++lane) {
    const int d = 4 * c4 + lane;
    if (d < p.depth) v[lane] = LOAD4(X, (n * p.depth + d) * p.plane + pixel).x;
  }
  STORE4(y, i, v);
}
