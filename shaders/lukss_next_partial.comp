#version 450
// For torch.quantile's rounding (lukss_threshold): per chunk of CHUNK pixels of U, how many keys
// are <= the selected key state[0], and the smallest key above it. One invocation per chunk;
// hist[3 chunk] = count, hist[3 chunk + 1] = smallest key above, hist[3 chunk + 2] = 1 if any.
#extension GL_GOOGLE_include_directive : require
#include "lukss_key.glsl"
#include "tensor_io.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int CHUNK = 64;

TENSOR_IN_F32(0, U);
layout(binding = 1) readonly buffer State { uint state[]; };
layout(binding = 2) writeonly buffer Hist { uint hist[]; };

layout(push_constant) uniform Push {
  int pixels;
  int chunks;
} p;

void main() {
  const int chunk = int(gl_GlobalInvocationID.x);
  if (chunk >= p.chunks) return;
  const uint selected = state[0];
  uint count = 0u, above = 0xFFFFFFFFu, any = 0u;
  const int end = min(p.pixels, (chunk + 1) * CHUNK);
  for (int q = chunk * CHUNK; q < end; ++q) {
    const uint key = lukssKey(LOAD4_F32(U, q).x);
    if (key <= selected) {
      ++count;
    } else {
      above = min(above, key);
      any = 1u;
    }
  }
  hist[3 * chunk] = count;
  hist[3 * chunk + 1] = above;
  hist[3 * chunk + 2] = any;
}
