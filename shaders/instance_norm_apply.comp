#version 450
// InstanceNorm's second pass on GPUs: combines a plane's slice statistics
// (instance_norm_slices.comp) and normalises one chunk of the plane, with the fused activation.
// Workgroup g takes plane g / chunks, pixels [chunk * chunkLen, + chunkLen). Every invocation
// combines the slices itself, in slice order (Chan, Golub and LeVeque's pairwise update of
// count, mean and M2): the same sequence everywhere, so every chunk of a plane uses the same
// statistics, bit for bit.
#extension GL_GOOGLE_include_directive : require
#include "activation.glsl"
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int ACT = 0;

TENSOR_IN(0, X);
TENSOR_IN_F32(1, stats);
TENSOR_OUT(2, y);

layout(push_constant) uniform Push {
  int planes, plane;
  int slices, sliceLen;
  int chunks, chunkLen;
  int c4, channels;
  float eps, alpha;
  int groupsX;
} p;

void main() {
  const int g = FOLDED_GROUP;
  if (g >= p.planes * p.chunks) return;
  const int planeIndex = g / p.chunks;
  const int first = (g - planeIndex * p.chunks) * p.chunkLen;
  const int end = min(p.plane, first + p.chunkLen);

  const int statsBase = 2 * planeIndex * p.slices;
  vec4 mean = LOAD4_F32(stats, statsBase);  // of x - shift
  vec4 m2 = LOAD4_F32(stats, statsBase + 1);
  float n = float(p.sliceLen);
  for (int s = 1; s < p.slices; ++s) {
    const float ns = float(min(p.sliceLen, p.plane - s * p.sliceLen));
    const vec4 delta = LOAD4_F32(stats, statsBase + 2 * s) - mean;
    const float total = n + ns;
    mean += delta * (ns / total);
    m2 += LOAD4_F32(stats, statsBase + 2 * s + 1) + delta * delta * (n * ns / total);
    n = total;
  }
  const vec4 rstd = 1.0 / sqrt(m2 / float(p.plane) + p.eps);

  // Lanes past the channel count are padding and stay zero whatever the activation gives at 0.
  const int base = planeIndex * p.plane;
  const vec4 shift = LOAD4(X, base);
  const bvec4 real = lessThan(ivec4(4 * (planeIndex % p.c4)) + ivec4(0, 1, 2, 3), ivec4(p.channels));
  for (int i = first + int(gl_LocalInvocationID.x); i < end; i += int(gl_WorkGroupSize.x)) {
    const vec4 r = activate(((LOAD4(X, base + i) - shift) - mean) * rstd, ACT, p.alpha);
    STORE4(y, base + i, mix(vec4(0.0), r, real));
  }
}
