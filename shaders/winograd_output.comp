#version 450
// Winograd F(4x4, 3x3), step 3 of 3: the output transform Y = A^T m A of every tile's 36 GEMM
// results (texel (e * cout4 + n4) * chunk + t, as conv_gemm wrote them), then bias, the
// residual (conv2dAdd) and the activation, written as NC4HW4 with zero padding lanes.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "activation.glsl"
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int ACT = 0;
layout(constant_id = 2) const bool RESIDUAL = false;

TENSOR_IN_F32(0, Mt);  // GEMM results of this chunk, fp32 (as winograd_input's tiles)
TENSOR_IN(1, Bias);  // cout4 texels
TENSOR_OUT(2, y);
TENSOR_IN(3, R);     // residual, NC4HW4 (Mt again when unused)

layout(push_constant) uniform Push {
  int outH, outW, cout, cout4;
  int tilesW, tilesPerImage;
  int tileBase, chunk;
  int groupsX;
  float alpha;
  int resC4, resOff4;  // residual: vec4 channels in all, and the first one added
  int act;  // the piecewise-linear activation when ACT is ACT_NONE (activation.glsl)
} p;

// One 1-D pass of A^T (F(4x4, 3x3)'s output transform): six values to four.
void at(const vec4 m[6], out vec4 o[4]) {
  o[0] = ((m[1] + m[2]) + (m[3] + m[4])) + m[0];
  o[1] = (m[1] - m[2]) + 2.0 * (m[3] - m[4]);
  o[2] = (m[1] + m[2]) + 4.0 * (m[3] + m[4]);
  o[3] = ((m[1] - m[2]) + 8.0 * (m[3] - m[4])) + m[5];
}

void main() {
  const int idx = FOLDED_INVOCATION;
  if (idx >= p.chunk * p.cout4) return;
  const int n4 = idx / p.chunk;
  const int t = idx - n4 * p.chunk;
  const int tile = p.tileBase + t;
  const int n = tile / p.tilesPerImage;
  const int ty = (tile - n * p.tilesPerImage) / p.tilesW;
  const int tx = tile - n * p.tilesPerImage - ty * p.tilesW;

  const int stride = p.cout4 * p.chunk;
  vec4 rows[6][4];  // rows[r][j] = (m A)[r][j]
  [[unroll]] for (int r = 0; r < 6; ++r) {
    vec4 m[6];
    [[unroll]] for (int c = 0; c < 6; ++c) m[c] = LOAD4_F32(Mt, (r * 6 + c) * stride + n4 * p.chunk + t);
    vec4 o[4];
    at(m, o);
    [[unroll]] for (int j = 0; j < 4; ++j) rows[r][j] = o[j];
  }
  const vec4 bias = LOAD4(Bias, n4);
  const bvec4 real = lessThan(ivec4(n4 * 4) + ivec4(0, 1, 2, 3), ivec4(p.cout));
  const int plane = p.outH * p.outW;
  const int yBase = (n * p.cout4 + n4) * plane;
  const int rBase = (n * p.resC4 + p.resOff4 + n4) * plane;
  [[unroll]] for (int j = 0; j < 4; ++j) {
    const int ox = tx * 4 + j;
    vec4 col[6];
    [[unroll]] for (int r = 0; r < 6; ++r) col[r] = rows[r][j];
    vec4 o[4];
    at(col, o);
    [[unroll]] for (int i = 0; i < 4; ++i) {
      const int oy = ty * 4 + i;
      if (oy >= p.outH || ox >= p.outW) continue;
      const int pix = oy * p.outW + ox;
      vec4 sum = o[i] + bias;
      if (RESIDUAL) sum += LOAD4(R, rBase + pix);
      STORE4(y, yBase + pix, mix(vec4(0.0), activate(sum, ACT, p.act, p.alpha), real));
    }
  }
}
