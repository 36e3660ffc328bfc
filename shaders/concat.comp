#version 450
// Concatenation along channels of up to 4 NC4HW4 tensors. Each output texel gathers its four
// lanes: output channel c comes from the input k with end[k-1] <= c < end[k], channel
// c - end[k-1]. When an input's channel count is not a multiple of 4 the lanes after it shift
// across texels, so each lane is fetched on its own; when a texel's lanes all come from one
// input at a texel-aligned offset it is one fetch. Lanes past the last channel are zero.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;  // output texels per invocation

TENSOR_IN(0, X0);
TENSOR_IN(1, X1);
TENSOR_IN(2, X2);
TENSOR_IN(3, X3);
TENSOR_OUT(4, y);

layout(push_constant) uniform Push {
  int total;  // output texels this dispatch writes, from texel `first` on
  int plane;  // d * h * w
  int c4;     // output channel texels
  int first;  // the planner copies the planes that need no gathering and dispatches the rest
  ivec4 end;  // exclusive end channel of each input; unused inputs repeat the last end
  ivec4 inC4;  // channel texels of each input
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

vec4 fetchInput(int k, int texel) {
  if (k == 0) return LOAD4(X0, texel);
  if (k == 1) return LOAD4(X1, texel);
  if (k == 2) return LOAD4(X2, texel);
  return LOAD4(X3, texel);
}

int inputOf(int c) { return c < p.end.x ? 0 : c < p.end.y ? 1 : c < p.end.z ? 2 : 3; }
int startOf(int k) { return k == 0 ? 0 : p.end[k - 1]; }

void main() {
  const int groupSize = int(gl_WorkGroupSize.x);
  const int group = FOLDED_GROUP;
  const int first = group * groupSize * PER_INVOCATION + int(gl_LocalInvocationID.x);
  const int channels = p.end.w;
  for (int k = 0; k < PER_INVOCATION; ++k) {
    const int j = first + k * groupSize;
    if (j >= p.total) return;
    const int i = p.first + j;
    const int pixel = i % p.plane;
    const int nc4 = i / p.plane;
    const int n = nc4 / p.c4, c0 = 4 * (nc4 - n * p.c4);
    const int k0 = inputOf(c0), local0 = c0 - startOf(k0);
    if ((local0 & 3) == 0 && inputOf(min(c0 + 3, channels - 1)) == k0) {
      // Aligned: the input texel's own padding lanes are zero, as the output's must be.
      STORE4(y, i, fetchInput(k0, (n * p.inC4[k0] + local0 / 4) * p.plane + pixel));
      continue;
    }
    vec4 r = vec4(0.0);
    for (int lane = 0; lane < 4; ++lane) {
      const int c = c0 + lane;
      if (c >= channels) break;
      const int kc = inputOf(c), local = c - startOf(kc);
      r[lane] = fetchInput(kc, (n * p.inC4[kc] + local / 4) * p.plane + pixel)[local & 3];
    }
    STORE4(y, i, r);
  }
}
