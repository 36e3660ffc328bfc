#version 450
// All-pairs 1-D correlation of NC4HW4 features (IGEV, not scaled by 1/sqrt(C)):
// out[n, x2, y, x1] = sum_c L[n, c, y, x1] * R[n, c, y, x2], an NC4HW4 {N, W, H, W} whose
// texel (x2 / 4, y, x1) packs 4 consecutive x2, the axis the geometry lookup reads along.
//
// GEMM per image row: rows x1, columns x2, k = channels. Each invocation owns TM x1 by TN4
// texels (4 TN4 values) of x2 (register blocking, docs/design.md §2). L texels are vec4
// along k; R texels are vec4 along k too, so each group of 4 x2 is transposed in registers
// into vec4 along x2 per channel. Every output is summed in channel order from 0 inside one
// invocation, which a plain C++ loop reproduces bit for bit on lavapipe (no FMA).
// Columns past W read as zero, so the output's padding lanes are 0.
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int TM = 8;
layout(constant_id = 2) const int TN4 = 4;

TENSOR_IN(0, L);
TENSOR_IN(1, R);
TENSOR_OUT(2, y);

layout(push_constant) uniform Push {
  int total;  // invocations
  int W, H, c4s, w4s;
  int mTiles, nTiles;
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int i = FOLDED_INVOCATION;
  if (i >= p.total) return;
  // x1 tiles fastest: neighbouring invocations write neighbouring texels and share R.
  const int mTile = i % p.mTiles;
  int t = i / p.mTiles;
  const int nTile = t % p.nTiles;
  const int row = t / p.nTiles;  // n * H + y
  const int n = row / p.H, yy = row - n * p.H;
  const int plane = p.H * p.W;
  const int inRow = n * p.c4s * plane + yy * p.W;
  const int x1Base = mTile * TM, n4Base = nTile * TN4;

  int aCol[TM];
  [[unroll]] for (int m = 0; m < TM; ++m) aCol[m] = inRow + min(x1Base + m, p.W - 1);
  int bCol[TN4][4];
  bool bIn[TN4][4];
  [[unroll]] for (int j = 0; j < TN4; ++j)
    [[unroll]] for (int q = 0; q < 4; ++q) {
      const int x2 = 4 * (n4Base + j) + q;
      bIn[j][q] = x2 < p.W;
      bCol[j][q] = inRow + min(x2, p.W - 1);
    }

  vec4 acc[TM][TN4];
  [[unroll]] for (int m = 0; m < TM; ++m)
    [[unroll]] for (int j = 0; j < TN4; ++j) acc[m][j] = vec4(0.0);

  for (int c4 = 0; c4 < p.c4s; ++c4) {
    const int off = c4 * plane;
    vec4 a[TM];
    [[unroll]] for (int m = 0; m < TM; ++m) a[m] = LOAD4(L, aCol[m] + off);
    [[unroll]] for (int j = 0; j < TN4; ++j) {
      vec4 b[4];
      [[unroll]] for (int q = 0; q < 4; ++q) b[q] = bIn[j][q] ? LOAD4(R, bCol[j][q] + off) : vec4(0.0);
      [[unroll]] for (int lane = 0; lane < 4; ++lane) {
        const vec4 bt = vec4(b[0][lane], b[1][lane], b[2][lane], b[3][lane]);
        [[unroll]] for (int m = 0; m < TM; ++m) acc[m][j] += a[m][lane] * bt;
      }
    }
  }

  [[unroll]] for (int j = 0; j < TN4; ++j) {
    const int n4 = n4Base + j;
    if (n4 >= p.w4s) break;
    const int outRow = ((n * p.w4s + n4) * p.H + yy) * p.W;
    [[unroll]] for (int m = 0; m < TM; ++m)
      if (x1Base + m < p.W) STORE4(y, outRow + x1Base + m, acc[m][j]);
  }
}
