#version 450
// Grouped and depthwise convolution over NC4HW4 tensors, one output texel (4 channels of one
// pixel) per invocation, bias, residual (conv2dAdd) and activation fused. Depthwise layers are memory-bound, so a
// plain direct loop serves them; groups = 1 goes to conv_gemm instead.
// Sum order per output: (ky, kx, input channel of the group), as in the C++ reference.
#extension GL_GOOGLE_include_directive : require
#include "activation.glsl"
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int KH = 3;
layout(constant_id = 2) const int KW = 3;
layout(constant_id = 3) const int SH = 1;
layout(constant_id = 4) const int SW = 1;
layout(constant_id = 5) const int PH = 1;
layout(constant_id = 6) const int PW = 1;
layout(constant_id = 7) const int DH = 1;
layout(constant_id = 8) const int DW = 1;
layout(constant_id = 9) const int ACT = 0;
layout(constant_id = 10) const bool DEPTHWISE = false;  // one input channel per output, same index
layout(constant_id = 11) const bool RESIDUAL = false;

TENSOR_IN(0, X);
TENSOR_IN(1, Wt);  // texel (oc4 * cinPerGroup + icg) * KH * KW + tap: 4 output lanes
TENSOR_IN(2, Bias);
TENSOR_OUT(3, y);
TENSOR_IN(4, R);  // residual, NC4HW4 (the input again when unused)

layout(push_constant) uniform Push {
  int inH, inW, cin4;
  int outH, outW, cout, cout4;
  int cinPerGroup, coutPerGroup;
  int total;  // output texels
  int groupsX;
  float alpha;
  int resC4, resOff4;  // residual: vec4 channels in all, and the first one added
} p;

void main() {
  const int group = FOLDED_GROUP;
  const int idx = group * int(gl_WorkGroupSize.x) + int(gl_LocalInvocationID.x);
  if (idx >= p.total) return;
  const int outPlane = p.outH * p.outW;
  const int ox = idx % p.outW;
  const int oy = (idx / p.outW) % p.outH;
  const int oc4 = (idx / outPlane) % p.cout4;
  const int n = idx / (outPlane * p.cout4);
  const int inPlane = p.inH * p.inW;
  const int xOff = n * p.cin4 * inPlane;

  ivec4 firstIn = ivec4(0);  // first input channel of each lane's group
  for (int j = 0; j < 4; ++j) firstIn[j] = (min(oc4 * 4 + j, p.cout - 1) / p.coutPerGroup) * p.cinPerGroup;

  vec4 acc = vec4(0.0);
  for (int ky = 0; ky < KH; ++ky) {
    for (int kx = 0; kx < KW; ++kx) {
      const int iy = oy * SH - PH + ky * DH;
      const int ix = ox * SW - PW + kx * DW;
      const bool ok = iy >= 0 && iy < p.inH && ix >= 0 && ix < p.inW;
      const int pix = ok ? iy * p.inW + ix : 0;
      const int tap = ky * KW + kx;
      if (DEPTHWISE) {
        const vec4 v = LOAD4(X, xOff + oc4 * inPlane + pix);
        acc += (ok ? v : vec4(0.0)) * LOAD4(Wt, oc4 * KH * KW + tap);
      } else {
        for (int icg = 0; icg < p.cinPerGroup; ++icg) {
          const vec4 w = LOAD4(Wt, (oc4 * p.cinPerGroup + icg) * KH * KW + tap);
          vec4 v;
          for (int j = 0; j < 4; ++j) {
            const int c = firstIn[j] + icg;
            v[j] = LOAD4(X, xOff + (c >> 2) * inPlane + pix)[c & 3];
          }
          acc += (ok ? v : vec4(0.0)) * w;
        }
      }
    }
  }
  vec4 sum = acc + LOAD4(Bias, oc4);
  if (RESIDUAL) sum += LOAD4(R, (n * p.resC4 + p.resOff4 + oc4) * outPlane + oy * p.outW + ox);
  const vec4 r = activate(sum, ACT, p.alpha);
  STORE4(y, idx, mix(vec4(0.0), r, lessThan(ivec4(oc4 * 4) + ivec4(0, 1, 2, 3), ivec4(p.cout))));
}
