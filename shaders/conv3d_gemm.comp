#version 450
// Conv3d over NC4DHW4 volumes as an implicit GEMM, bias and activation fused.
//
// GEMM view: rows m = output voxels ((oz * outH + oy) * outW + ox), columns n = output
// channels, k = (kz, ky, kx, input channel). Each invocation owns TM voxels x TN4 vec4 of
// channels (register blocking, docs/design.md §2); the input is read as vec4 along k (4
// channels of one voxel per texel), the weights as vec4 along n, both through texel buffers.
// Every output is summed in k order (kz, ky, kx, channel) inside one invocation, so results are
// reproducible and equal, bit for bit on lavapipe, to the C++ reference's loop in that order.
// No shared-memory variant: the 3-D layers are a few percent of IGEV's FLOPs.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "activation.glsl"
#include "tensor_io.glsl"

layout(local_size_x_id = 0, local_size_y_id = 1) in;
layout(constant_id = 2) const int TM = 8;
layout(constant_id = 3) const int TN4 = 4;
layout(constant_id = 4) const int KD = 3;
layout(constant_id = 5) const int KH = 3;
layout(constant_id = 6) const int KW = 3;
layout(constant_id = 7) const int S = 1;  // stride, the same along D, H, W
layout(constant_id = 8) const int P = 1;  // padding, the same along D, H, W
layout(constant_id = 9) const int ACT = 0;

TENSOR_IN(0, X);     // input, NC4DHW4
TENSOR_IN(1, Wt);    // texel ((tap * cin4 + c4) * 4 + lane) * cout4 + n4, tap = (kz * KH + ky) * KW + kx
TENSOR_IN(2, Bias);  // cout4 texels
TENSOR_OUT(3, y);

layout(push_constant) uniform Push {
  int inD, inH, inW, cin4;
  int outD, outH, outW, cout;
  int cout4;
  int M;  // outD * outH * outW
  float alpha;
  int zFold;  // gl_WorkGroupID.z = batch * zFold + f: M tiles beyond the x limit continue in f
} p;

// A 1x1x1, stride-1, unpadded layer never reads outside the input.
const bool POINTWISE = KD == 1 && KH == 1 && KW == 1 && S == 1 && P == 0;
const int LM = int(gl_WorkGroupSize.x);
const int LN = int(gl_WorkGroupSize.y);

void main() {
  const int lm = int(gl_LocalInvocationID.x);
  const int ln = int(gl_LocalInvocationID.y);
  const int mTile = int(gl_WorkGroupID.x) + int(gl_WorkGroupID.z % p.zFold) * int(gl_NumWorkGroups.x);
  const int mBase = mTile * LM * TM + lm * TM;
  const int n4Base = int(gl_WorkGroupID.y) * LN * TN4 + ln * TN4;
  const int batch = int(gl_WorkGroupID.z) / p.zFold;
  const int inPlane = p.inH * p.inW;
  const int inVolume = p.inD * inPlane;
  const int xOff = batch * p.cin4 * inVolume;
  const int outPlane = p.outH * p.outW;

  vec4 acc[TM][TN4];
  int izS[TM], iyS[TM], ixS[TM];  // the input voxel of tap (0, 0, 0)
  [[unroll]] for (int i = 0; i < TM; ++i) {
    [[unroll]] for (int j = 0; j < TN4; ++j) acc[i][j] = vec4(0.0);
    const int m = min(mBase + i, p.M - 1);
    const int oz = m / outPlane;
    const int r = m - oz * outPlane;
    const int oy = r / p.outW;
    izS[i] = oz * S - P;
    iyS[i] = oy * S - P;
    ixS[i] = (r - oy * p.outW) * S - P;
  }
  int nCol[TN4];
  [[unroll]] for (int j = 0; j < TN4; ++j) nCol[j] = min(n4Base + j, p.cout4 - 1);

  for (int kz = 0; kz < KD; ++kz) {
    for (int ky = 0; ky < KH; ++ky) {
      for (int kx = 0; kx < KW; ++kx) {
        const int tap = (kz * KH + ky) * KW + kx;
        int base[TM];
        bool ok[TM];
        [[unroll]] for (int i = 0; i < TM; ++i) {
          const int iz = izS[i] + kz, iy = iyS[i] + ky, ix = ixS[i] + kx;
          ok[i] = iz >= 0 && iz < p.inD && iy >= 0 && iy < p.inH && ix >= 0 && ix < p.inW;
          base[i] = xOff + (ok[i] ? iz * inPlane + iy * p.inW + ix : 0);
        }
        for (int c4 = 0; c4 < p.cin4; ++c4) {
          vec4 a[TM];
          [[unroll]] for (int i = 0; i < TM; ++i) {
            const vec4 v = LOAD4(X, base[i] + c4 * inVolume);
            a[i] = POINTWISE || ok[i] ? v : vec4(0.0);
          }
          const int wRow = (tap * p.cin4 + c4) * 4;
          [[unroll]] for (int lane = 0; lane < 4; ++lane) {
            [[unroll]] for (int j = 0; j < TN4; ++j) {
              const vec4 b = LOAD4(Wt, (wRow + lane) * p.cout4 + nCol[j]);
              [[unroll]] for (int i = 0; i < TM; ++i) acc[i][j] += a[i][lane] * b;
            }
          }
        }
      }
    }
  }

  const int yOff = batch * p.cout4 * p.M;
  [[unroll]] for (int j = 0; j < TN4; ++j) {
    const int n4 = n4Base + j;
    if (n4 >= p.cout4) continue;
    const vec4 bias = LOAD4(Bias, n4);
    const bvec4 real = lessThan(ivec4(n4 * 4) + ivec4(0, 1, 2, 3), ivec4(p.cout));
    [[unroll]] for (int i = 0; i < TM; ++i) {
      const int m = mBase + i;
      if (m >= p.M) continue;
      const vec4 v = activate(acc[i][j] + bias, ACT, p.alpha);
      STORE4(y, yOff + n4 * p.M + m, mix(vec4(0.0), v, real));
    }
  }
}
