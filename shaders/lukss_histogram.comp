#version 450
// One pass of LU-KSS's radix select of the order statistic tau is read from: among the pixels of
// U whose keys (lukss_key.glsl) match the prefix selected so far (the bits above SHIFT + 4), count
// those whose 4-bit digit at SHIFT is BIN. One invocation per (chunk of CHUNK pixels, bin),
// counting its chunk in pixel order: integer counts, no atomics, the same result however the
// invocations are scheduled. hist[bin * chunks + chunk].
#extension GL_GOOGLE_include_directive : require
#include "lukss_key.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int CHUNK = 256;

layout(binding = 0) uniform samplerBuffer U;
layout(binding = 1) readonly buffer State { uint state[]; };  // [0] prefix, [1] rank left (lukss_select)
layout(binding = 2) writeonly buffer Hist { uint hist[]; };

layout(push_constant) uniform Push {
  int pixels;
  int chunks;
  int pass;   // 0: no prefix yet
  int shift;  // 28 - 4 * pass
  int groupsX;
} p;

void main() {
  const int i = (int(gl_WorkGroupID.y) * p.groupsX + int(gl_WorkGroupID.x)) * int(gl_WorkGroupSize.x) +
                int(gl_LocalInvocationID.x);
  if (i >= 16 * p.chunks) return;
  const int bin = i / p.chunks, chunk = i - bin * p.chunks;
  const uint mask = p.pass == 0 ? 0u : (0xFFFFFFFFu << uint(p.shift + 4));
  const uint prefix = p.pass == 0 ? 0u : state[0];
  const int end = min(p.pixels, (chunk + 1) * CHUNK);
  uint count = 0u;
  for (int q = chunk * CHUNK; q < end; ++q) {
    const uint key = lukssKey(texelFetch(U, q).x);
    if ((key & mask) == prefix && ((key >> uint(p.shift)) & 15u) == uint(bin)) ++count;
  }
  hist[i] = count;
}
