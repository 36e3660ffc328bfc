#version 450
// Elementwise ops on NC4HW4 tensors (and NC4DHW4 volumes): an activation of A, or A (+|*) B
// with B broadcast where its extent is 1. Reads through texel buffers (branch-free gathers on lavapipe), writes vec4.
#extension GL_GOOGLE_include_directive : require
#include "activation.glsl"
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int OP = 0;  // 0: activation of A, 1: A + B, 2: A * B
layout(constant_id = 2) const int ACT = 0;
layout(constant_id = 3) const bool BROADCAST = false;  // B is not laid out like A
layout(constant_id = 4) const int PER_INVOCATION = 8;  // texels per invocation

TENSOR_IN(0, A);
TENSOR_IN(1, B);
TENSOR_OUT(2, outData);

layout(push_constant) uniform Push {
  int total;  // texels of the output
  int c4, d, h, w;  // d: depth of a volume, 1 for images
  int channels;  // real channel count; lanes past it are padding and written as zero
  float alpha;
  int bStrideN, bStrideC4, bStrideD, bStrideH, bStrideW;  // B texel strides, 0 on broadcast dims
  int bSplatChannel;  // B has one channel: use its lane 0 for all four lanes
  int groupsX;        // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int groupSize = int(gl_WorkGroupSize.x);
  const int group = FOLDED_GROUP;
  const int first = group * groupSize * PER_INVOCATION + int(gl_LocalInvocationID.x);
  const bool padded = (p.channels & 3) != 0;
  for (int k = 0; k < PER_INVOCATION; ++k) {
    const int i = first + k * groupSize;
    if (i >= p.total) return;
    vec4 a = LOAD4(A, i);
    vec4 r;
    int c4 = 0;
    if (BROADCAST || padded) c4 = (i / (p.d * p.h * p.w)) % p.c4;
    if (OP == 0) {
      r = activate(a, ACT, p.alpha);
    } else {
      int bi = i;
      if (BROADCAST) {
        const int x = i % p.w;
        const int y = (i / p.w) % p.h;
        const int z = (i / (p.w * p.h)) % p.d;
        const int n = i / (p.w * p.h * p.d * p.c4);
        bi = n * p.bStrideN + c4 * p.bStrideC4 + z * p.bStrideD + y * p.bStrideH + x * p.bStrideW;
      }
      vec4 b = LOAD4(B, bi);
      if (p.bSplatChannel != 0) b = vec4(b.x);
      r = OP == 1 ? a + b : a * b;
    }
    if (padded && c4 == p.c4 - 1) r = mix(vec4(0.0), r, lessThan(ivec4(c4 * 4) + ivec4(0, 1, 2, 3), ivec4(p.channels)));
    STORE4(outData, i, r);
  }
}
