#version 450
// InstanceNorm's first pass on GPUs (ops/instance_norm.cpp): the statistics of one slice of a
// texel plane, so that a few large planes (IGEV's stem: 8) still fill a GPU's workgroups.
// Workgroup g takes plane g / slices, slice g % slices: pixels [slice * sliceLen, + sliceLen),
// the last one shorter. It writes the slice's mean of x - shift (shift: the plane's first pixel,
// as in instance_norm.comp) and M2, its sum of squared deviations from that mean, in the
// corrected two-pass form; instance_norm_apply.comp combines the slices in order.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;

TENSOR_IN(0, X);
TENSOR_OUT_F32(1, stats);  // texel 2 * (plane * slices + slice): the mean, then M2

layout(push_constant) uniform Push {
  int planes;  // n * c4
  int plane;   // h * w texels
  int slices, sliceLen;
  int groupsX;
} p;

#include "plane_sums.glsl"

void main() {
  const int g = FOLDED_GROUP;
  if (g >= p.planes * p.slices) return;  // uniform across the workgroup, so barriers stay legal
  const int planeIndex = g / p.slices;
  const int first = (g - planeIndex * p.slices) * p.sliceLen;
  const int end = min(p.plane, first + p.sliceLen);
  const int base = planeIndex * p.plane;
  const int lid = int(gl_LocalInvocationID.x), step = int(gl_WorkGroupSize.x);
  const vec4 shift = LOAD4(X, base);
  const float invN = 1.0 / float(end - first);

  vec4 s = vec4(0.0);
  for (int i = first + lid; i < end; i += step) s += LOAD4(X, base + i) - shift;
  partA[lid] = s;
  partB[lid] = vec4(0.0);
  reduceTree();
  const vec4 mean = partA[0] * invN;
  barrier();  // every invocation has read the totals before they are overwritten

  vec4 sd = vec4(0.0), sq = vec4(0.0);
  for (int i = first + lid; i < end; i += step) {
    const vec4 d = (LOAD4(X, base + i) - shift) - mean;
    sd += d;
    sq += d * d;
  }
  partA[lid] = sd;
  partB[lid] = sq;
  reduceTree();
  if (lid == 0) {
    STORE4_F32(stats, 2 * g, mean);
    STORE4_F32(stats, 2 * g + 1, max(partB[0] - partA[0] * partA[0] * invN, vec4(0.0)));
  }
}
