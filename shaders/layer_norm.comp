#version 450
// LayerNorm over the channels of each (n, y, x) position of an NC4HW4 tensor (the features of
// each token of a token matrix): y = (x - mean) / sqrt(biased variance + eps) * gamma + beta.
//
// One invocation per position, in a fixed order (design.md §2: deterministic, whatever the
// thread count); on lavapipe that is faster than a workgroup reduction. The statistics are
// taken of x - shift, shift = the first channel's value: for DINOv2's large-mean tokens that
// difference is exact (Sterbenz) and small, so no large common offset is cancelled later. The
// variance is the corrected two-pass form, (sum d^2 - (sum d)^2 / C) / C with d = x - shift -
// mean, whose second term removes the mean's rounding error to first order. Sums are kept per
// lane and added (x + y) + (z + w).
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;

TENSOR_IN(0, X);
TENSOR_IN(1, Gamma);  // c4 texels
TENSOR_IN(2, Beta);
TENSOR_OUT(3, y);

layout(push_constant) uniform Push {
  int positions;  // n * h * w
  int plane;      // h * w
  int channels, c4;
  float eps;
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

float laneSum(vec4 v) { return (v.x + v.y) + (v.z + v.w); }

void main() {
  const int group = FOLDED_GROUP;
  const int idx = group * int(gl_WorkGroupSize.x) + int(gl_LocalInvocationID.x);
  if (idx >= p.positions) return;
  const int n = idx / p.plane;
  const int base = n * p.c4 * p.plane + (idx - n * p.plane);
  // Lanes of the last texel past the channel count are padding: left out of the sums.
  const bvec4 real = lessThan(ivec4(0, 1, 2, 3), ivec4(p.channels - 4 * (p.c4 - 1)));
  const vec4 tail = vec4(real);
  const float shift = LOAD4(X, base).x;
  const float invC = 1.0 / float(p.channels);

  vec4 s = vec4(0.0);
  for (int c4 = 0; c4 < p.c4; ++c4) {
    const vec4 mask = c4 == p.c4 - 1 ? tail : vec4(1.0);
    s += (LOAD4(X, base + c4 * p.plane) - shift) * mask;
  }
  const float mean = laneSum(s) * invC;  // of x - shift

  vec4 sd = vec4(0.0), sq = vec4(0.0);
  for (int c4 = 0; c4 < p.c4; ++c4) {
    const vec4 mask = c4 == p.c4 - 1 ? tail : vec4(1.0);
    const vec4 d = ((LOAD4(X, base + c4 * p.plane) - shift) - mean) * mask;
    sd += d;
    sq += d * d;
  }
  const float sumD = laneSum(sd);
  const float variance = max((laneSum(sq) - sumD * sumD * invC) * invC, 0.0);
  const float rstd = 1.0 / sqrt(variance + p.eps);

  for (int c4 = 0; c4 < p.c4; ++c4) {
    const vec4 d = (LOAD4(X, base + c4 * p.plane) - shift) - mean;
    const vec4 r = d * rstd * LOAD4(Gamma, c4) + LOAD4(Beta, c4);
    STORE4(y, base + c4 * p.plane, c4 == p.c4 - 1 ? mix(vec4(0.0), r, real) : r);
  }
}
