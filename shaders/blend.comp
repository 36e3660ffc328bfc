#version 450
// blend over NC4HW4: a * w + b * (1 - w) in PyTorch's order, w either a's shape or one channel
// that every channel of a and b shares. Padding lanes of the output are zero, also where a
// shared w is not finite (0 * inf would be NaN there).
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;  // output texels per invocation
layout(constant_id = 2) const bool SHARED_WEIGHT = false;  // w has one channel, a more

TENSOR_IN(0, A);
TENSOR_IN(1, B);
TENSOR_IN(2, W);
TENSOR_OUT(3, outData);

layout(push_constant) uniform Push {
  int total;     // texels of a
  int plane;     // height * width
  int c4;        // channel texels of a
  int channels;  // C
  int groupsX;   // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int groupSize = int(gl_WorkGroupSize.x);
  const int group = FOLDED_GROUP;
  const int first = group * groupSize * PER_INVOCATION + int(gl_LocalInvocationID.x);
  for (int k = 0; k < PER_INVOCATION; ++k) {
    const int i = first + k * groupSize;
    if (i >= p.total) return;
    const int pixel = i % p.plane;
    const int nc4 = i / p.plane;
    const int n = nc4 / p.c4, c4 = nc4 - n * p.c4;
    const vec4 w = SHARED_WEIGHT ? vec4(LOAD4(W, n * p.plane + pixel).x) : LOAD4(W, i);
    vec4 result = LOAD4(A, i) * w + LOAD4(B, i) * (1.0 - w);
    if (c4 == p.c4 - 1)
      result = mix(vec4(0.0), result, lessThan(ivec4(4 * c4) + ivec4(0, 1, 2, 3), ivec4(p.channels)));
    STORE4(outData, i, result);
  }
}
