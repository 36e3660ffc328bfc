#version 450
// InstanceNorm2d (affine=False) of an NC4HW4 tensor, with an optional fused activation:
// y = act((x - mean) / sqrt(biased variance + eps)), statistics per (n, c) over H x W.
//
// One workgroup per texel plane (4 channels at once, one per lane). Each invocation sums its
// strided share of the plane in a fixed order, then a fixed tree in shared memory adds the
// partial sums: deterministic whatever the thread count, no atomics. On GPUs a large plane is
// spread over many workgroups instead (instance_norm_slices.comp, instance_norm_apply.comp). As in layer_norm.comp the
// sums are of x - shift (shift = the plane's first pixel), so a large common offset is removed
// exactly before summing, and the variance is the corrected two-pass form
// (sum d^2 - (sum d)^2 / N) / N with d = x - shift - mean.
#extension GL_GOOGLE_include_directive : require
#include "activation.glsl"
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int ACT = 0;

TENSOR_IN(0, X);
TENSOR_OUT(1, y);

layout(push_constant) uniform Push {
  int planes;  // n * c4
  int plane;   // h * w texels
  int c4, channels;
  float eps, alpha;
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

#include "plane_sums.glsl"

void main() {
  const int planeIndex = FOLDED_GROUP;
  if (planeIndex >= p.planes) return;  // uniform across the workgroup, so barriers stay legal
  const int base = planeIndex * p.plane;
  const int lid = int(gl_LocalInvocationID.x), step = int(gl_WorkGroupSize.x);
  const vec4 shift = LOAD4(X, base);
  const float invN = 1.0 / float(p.plane);

  vec4 s = vec4(0.0);
  for (int i = lid; i < p.plane; i += step) s += LOAD4(X, base + i) - shift;
  partA[lid] = s;
  partB[lid] = vec4(0.0);
  reduceTree();
  const vec4 mean = partA[0] * invN;  // of x - shift
  barrier();  // every invocation has read the totals before they are overwritten

  vec4 sd = vec4(0.0), sq = vec4(0.0);
  for (int i = lid; i < p.plane; i += step) {
    const vec4 d = (LOAD4(X, base + i) - shift) - mean;
    sd += d;
    sq += d * d;
  }
  partA[lid] = sd;
  partB[lid] = sq;
  reduceTree();
  const vec4 variance = max((partB[0] - partA[0] * partA[0] * invN) * invN, vec4(0.0));
  const vec4 rstd = 1.0 / sqrt(variance + p.eps);

  // Lanes past the channel count are padding and stay zero whatever the activation gives at 0.
  const int c4 = planeIndex % p.c4;
  const bvec4 real = lessThan(ivec4(4 * c4) + ivec4(0, 1, 2, 3), ivec4(p.channels));
  for (int i = lid; i < p.plane; i += step) {
    const vec4 r = activate(((LOAD4(X, base + i) - shift) - mean) * rstd, ACT, p.alpha);
    STORE4(y, base + i, mix(vec4(0.0), r, real));
  }
}
