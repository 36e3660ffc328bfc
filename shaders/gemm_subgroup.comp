// requires: GL_KHR_shader_subgroup_ballot
#version 450
// The pointwise convolution (1x1, stride 1, unpadded: every linear layer and Winograd's
// batched GEMM) for CPU drivers whose SIMD lanes are an 8-wide subgroup (lavapipe with
// 256-bit vectors). conv_gemm puts pixels on the lanes and reads each weight texel with a
// gather whose 8 addresses are all the same; a gather costs several arithmetic steps, and
// those wasted ones bound the kernel. Here the lanes also split the output channels: each lane
// reads its own pixels and its own weight columns, and subgroupBroadcast hands every lane the
// pixel values of the others: fewer gathers for the same arithmetic.
//
// A workgroup is one subgroup and owns 8 * TMS pixels x 8 * TN4 vec4 of channels; lane l
// loads pixels mBase + s * 8 + l and owns channel texels n4Base + j * 8 + l. Every output is
// summed in the order of conv_gemm (k = channel, then lane of the vec4), so both kernels give
// the same bits.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_ballot : require
#include "activation.glsl"
#include "tensor_io.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 0) const int SG = 8;  // the workgroup: one subgroup of exactly 8 lanes
layout(constant_id = 1) const int TMS = 4;
layout(constant_id = 2) const int TN4 = 1;
layout(constant_id = 3) const int ACT = 0;
layout(constant_id = 4) const bool RESIDUAL = false;

TENSOR_IN(0, X);     // input, NC4HW4 (H x W = M pixels)
TENSOR_IN(1, Wt);    // as conv_gemm's, one tap
TENSOR_IN(2, Bias);  // cout4 texels
TENSOR_OUT(3, y);
TENSOR_IN(4, R);     // residual, NC4HW4 (the input again when unused)

// conv_gemm's push constants; the spatial ones are unused here.
layout(push_constant) uniform Push {
  int inH, inW, cin4;
  int outH, outW, cout, cout4;
  int M;
  float alpha;
  int zFold;
  int resC4, resOff4;
  int weightSet;
} p;

// subgroupBroadcast needs a constant lane before SPIR-V 1.5: one statement per lane.
#define ACCUMULATE_FROM(q)                                                       \
  {                                                                              \
    const vec4 av = subgroupBroadcast(a[s], q);                                  \
    [[unroll]] for (int j = 0; j < TN4; ++j) {                                   \
      vec4 sum = acc[s * SG + q][j];                                             \
      sum += av.x * b[0][j];                                                     \
      sum += av.y * b[1][j];                                                     \
      sum += av.z * b[2][j];                                                     \
      sum += av.w * b[3][j];                                                     \
      acc[s * SG + q][j] = sum;                                                  \
    }                                                                            \
  }

void main() {
  const int lane = int(gl_SubgroupInvocationID);
  const int mTile = int(gl_WorkGroupID.x) + int(gl_WorkGroupID.z % p.zFold) * int(gl_NumWorkGroups.x);
  const int mBase = mTile * SG * TMS;
  const int n4Base = int(gl_WorkGroupID.y) * SG * TN4;
  const int batch = int(gl_WorkGroupID.z) / p.zFold;
  const int xOff = batch * p.cin4 * p.M;
  const int wOff = batch * p.weightSet;

  int row[TMS];
  [[unroll]] for (int s = 0; s < TMS; ++s) row[s] = xOff + min(mBase + s * SG + lane, p.M - 1);
  int col[TN4];
  [[unroll]] for (int j = 0; j < TN4; ++j) col[j] = wOff + min(n4Base + j * SG + lane, p.cout4 - 1);
  vec4 acc[SG * TMS][TN4];
  [[unroll]] for (int i = 0; i < SG * TMS; ++i)
    [[unroll]] for (int j = 0; j < TN4; ++j) acc[i][j] = vec4(0.0);

  for (int c4 = 0; c4 < p.cin4; ++c4) {
    vec4 a[TMS];
    [[unroll]] for (int s = 0; s < TMS; ++s) a[s] = LOAD4(X, row[s] + c4 * p.M);
    vec4 b[4][TN4];
    [[unroll]] for (int k = 0; k < 4; ++k)
      [[unroll]] for (int j = 0; j < TN4; ++j) b[k][j] = LOAD4(Wt, (c4 * 4 + k) * p.cout4 + col[j]);
    [[unroll]] for (int s = 0; s < TMS; ++s) {
      ACCUMULATE_FROM(0)
      ACCUMULATE_FROM(1)
      ACCUMULATE_FROM(2)
      ACCUMULATE_FROM(3)
      ACCUMULATE_FROM(4)
      ACCUMULATE_FROM(5)
      ACCUMULATE_FROM(6)
      ACCUMULATE_FROM(7)
    }
  }

  const int yOff = batch * p.cout4 * p.M;
  const int rOff = (batch * p.resC4 + p.resOff4) * p.M;
  [[unroll]] for (int j = 0; j < TN4; ++j) {
    const int n4 = n4Base + j * SG + lane;
    if (n4 >= p.cout4) continue;
    const vec4 bias = LOAD4(Bias, n4);
    const bvec4 real = lessThan(ivec4(n4 * 4) + ivec4(0, 1, 2, 3), ivec4(p.cout));
    [[unroll]] for (int i = 0; i < SG * TMS; ++i) {
      const int m = mBase + i;
      if (m >= p.M) continue;
      vec4 sum = acc[i][j] + bias;
      if (RESIDUAL) sum += LOAD4(R, rOff + n4 * p.M + m);
      STORE4(y, yOff + n4 * p.M + m, mix(vec4(0.0), activate(sum, ACT, p.alpha), real));
    }
  }
}
