#version 450
// Conv3d for layers with few input channels (IGEV's 8- and 16-channel volumes), bias and
// activation fused. Same GEMM as conv3d_gemm.comp, but each invocation owns TM consecutive
// output voxels of one row (fixed oz, oy) and reads each input row segment once for all KW
// taps along x: a k3 s1 layer fetches (TM + 2) input texels per row and channel block instead
// of 3 TM. That needs every input channel of the segment in registers at once (CIN4 vec4
// blocks, a compile-time constant), which is why it is for narrow inputs only.
// Sum order per output: kz, ky, kx, then input channels, as conv3d_gemm and the C++ reference.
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
layout(constant_id = 10) const int CIN4 = 2;  // input vec4 channel blocks

TENSOR_IN(0, X);     // input, NC4DHW4
TENSOR_IN(1, Wt);    // texel ((tap * cin4 + c4) * 4 + lane) * cout4 + n4, tap = (kz * KH + ky) * KW + kx
TENSOR_IN(2, Bias);  // cout4 texels
TENSOR_OUT(3, y);

layout(push_constant) uniform Push {
  int inD, inH, inW;
  int outD, outH, outW, cout, cout4;
  int tilesPerRow;  // ceil(outW / TM)
  int tiles;        // outD * outH * tilesPerRow
  float alpha;
  int zFold;  // gl_WorkGroupID.z = batch * zFold + f: tiles beyond the x limit continue in f
} p;

const int LM = int(gl_WorkGroupSize.x);
const int LN = int(gl_WorkGroupSize.y);
const int SPAN = (TM - 1) * S + KW;  // input texels along x the TM outputs read

void main() {
  const int lm = int(gl_LocalInvocationID.x);
  const int ln = int(gl_LocalInvocationID.y);
  const int group = int(gl_WorkGroupID.x) + int(gl_WorkGroupID.z % p.zFold) * int(gl_NumWorkGroups.x);
  const int tile = group * LM + lm;
  if (tile >= p.tiles) return;  // nothing below synchronises, so an invocation may leave early
  const int batch = int(gl_WorkGroupID.z) / p.zFold;
  const int n4Base = int(gl_WorkGroupID.y) * LN * TN4 + ln * TN4;
  const int row = tile / p.tilesPerRow;
  const int ox0 = (tile - row * p.tilesPerRow) * TM;
  const int oz = row / p.outH;
  const int oy = row - oz * p.outH;
  const int ix0 = ox0 * S - P;
  const int inPlane = p.inH * p.inW;
  const int inVolume = p.inD * inPlane;
  const int xOff = batch * CIN4 * inVolume;

  bool okX[SPAN];
  [[unroll]] for (int t = 0; t < SPAN; ++t) okX[t] = ix0 + t >= 0 && ix0 + t < p.inW;
  vec4 acc[TM][TN4];
  [[unroll]] for (int i = 0; i < TM; ++i)
    [[unroll]] for (int j = 0; j < TN4; ++j) acc[i][j] = vec4(0.0);
  int nCol[TN4];
  [[unroll]] for (int j = 0; j < TN4; ++j) nCol[j] = min(n4Base + j, p.cout4 - 1);

  for (int kz = 0; kz < KD; ++kz) {
    const int iz = oz * S - P + kz;
    if (iz < 0 || iz >= p.inD) continue;
    for (int ky = 0; ky < KH; ++ky) {
      const int iy = oy * S - P + ky;
      if (iy < 0 || iy >= p.inH) continue;
      const int base = xOff + iz * inPlane + iy * p.inW + ix0;
      vec4 a[CIN4][SPAN];
      [[unroll]] for (int c4 = 0; c4 < CIN4; ++c4)
        [[unroll]] for (int t = 0; t < SPAN; ++t) {
          const vec4 v = LOAD4(X, okX[t] ? base + c4 * inVolume + t : 0);
          a[c4][t] = okX[t] ? v : vec4(0.0);
        }
      [[unroll]] for (int kx = 0; kx < KW; ++kx) {
        const int tap = (kz * KH + ky) * KW + kx;
        [[unroll]] for (int c4 = 0; c4 < CIN4; ++c4) {
          const int wRow = (tap * CIN4 + c4) * 4;
          [[unroll]] for (int lane = 0; lane < 4; ++lane) {
            [[unroll]] for (int j = 0; j < TN4; ++j) {
              const vec4 b = LOAD4(Wt, (wRow + lane) * p.cout4 + nCol[j]);
              [[unroll]] for (int i = 0; i < TM; ++i) acc[i][j] += a[c4][i * S + kx][lane] * b;
            }
          }
        }
      }
    }
  }

  const int outVolume = p.outD * p.outH * p.outW;
  const int yOff = batch * p.cout4 * outVolume + row * p.outW + ox0;
  [[unroll]] for (int j = 0; j < TN4; ++j) {
    const int n4 = n4Base + j;
    if (n4 >= p.cout4) continue;
    const vec4 bias = LOAD4(Bias, n4);
    const bvec4 real = lessThan(ivec4(n4 * 4) + ivec4(0, 1, 2, 3), ivec4(p.cout));
    [[unroll]] for (int i = 0; i < TM; ++i) {
      if (ox0 + i >= p.outW) continue;
      const vec4 v = activate(acc[i][j] + bias, ACT, p.alpha);
      STORE4(y, yOff + n4 * outVolume + i, mix(vec4(0.0), v, real));
    }
  }
}
