// Two vec4 sums over a workgroup, added in a fixed tree in shared memory: deterministic whatever
// the thread count, no atomics. The shader declares local_size_x before including this.
#ifndef COGSTEREO_PLANE_SUMS_GLSL
#define COGSTEREO_PLANE_SUMS_GLSL

shared vec4 partA[gl_WorkGroupSize.x];
shared vec4 partB[gl_WorkGroupSize.x];

// Adds the workgroup's partA (and partB); the totals end up in element 0.
void reduceTree() {
  for (uint stride = gl_WorkGroupSize.x / 2; stride > 0; stride /= 2) {
    barrier();
    if (gl_LocalInvocationID.x < stride) {
      partA[gl_LocalInvocationID.x] += partA[gl_LocalInvocationID.x + stride];
      partB[gl_LocalInvocationID.x] += partB[gl_LocalInvocationID.x + stride];
    }
  }
  barrier();
}

#endif
