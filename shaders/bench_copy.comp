#version 450
// cogstereo bench peaks: device memory bandwidth, as the runtime's kernels move data. COPY:
// each texel read (texel buffer, or storage with the storage variant) and written (storage
// buffer); otherwise a read-only pass that sums PER_INVOCATION texels and writes one, so that
// almost all traffic is reads.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;
layout(constant_id = 2) const bool COPY = true;

TENSOR_IN(0, src);
TENSOR_OUT(1, dst);

layout(push_constant) uniform Push {
  int total;  // texels of src
}
p;

void main() {
  // Consecutive invocations touch consecutive texels at every step: coalesced on a GPU, one
  // SIMD gather of adjacent addresses on a CPU driver.
  const int invocations = int(gl_NumWorkGroups.x * gl_WorkGroupSize.x);
  const int first = int(gl_GlobalInvocationID.x);
  vec4 sum = vec4(0.0);
  for (int k = 0; k < PER_INVOCATION; ++k) {
    const int i = first + k * invocations;
    if (i >= p.total) break;
    const vec4 v = LOAD4(src, i);
    if (COPY)
      STORE4(dst, i, v);
    else
      sum += v;
  }
  if (!COPY) STORE4(dst, first, sum);
}
