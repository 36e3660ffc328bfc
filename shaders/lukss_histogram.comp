#version 450
// One pass of LU-KSS's radix select of the order statistic anchors are compared with: among the
// pixels of U whose keys (lukss_key.glsl) match the prefix selected so far (the bits above
// SHIFT + 4), count them by their 4-bit digit at SHIFT. One invocation per chunk of CHUNK pixels,
// 16 counters in registers: integer counts, no atomics, the same result however the invocations
// are scheduled. hist[bin * chunks + chunk].
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "lukss_key.glsl"
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int CHUNK = 256;

TENSOR_IN_F32(0, U);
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
  const int i = FOLDED_INVOCATION;
  const int chunk = i;
  if (chunk >= p.chunks) return;
  const uint mask = p.pass == 0 ? 0u : (0xFFFFFFFFu << uint(p.shift + 4));
  const uint prefix = p.pass == 0 ? 0u : state[0];
  const int end = min(p.pixels, (chunk + 1) * CHUNK);
  uint count[16];
  [[unroll]] for (int b = 0; b < 16; ++b) count[b] = 0u;
  for (int q = chunk * CHUNK; q < end; ++q) {
    const uint key = lukssKey(LOAD4_F32(U, q).x);
    // 16 means "not counted": the key does not match the prefix.
    const uint digit = (key & mask) == prefix ? (key >> uint(p.shift)) & 15u : 16u;
    [[unroll]] for (int b = 0; b < 16; ++b) count[b] += digit == uint(b) ? 1u : 0u;
  }
  [[unroll]] for (int b = 0; b < 16; ++b) hist[b * p.chunks + chunk] = count[b];
}
