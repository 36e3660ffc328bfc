#version 450
// Winograd F(4x4, 3x3), step 1 of 3: the input transform V = B^T d B of every 6x6 input tile
// (stride 4, one pixel of zero padding around the image) for one vec4 of input channels.
// V is laid out as the batched GEMM (conv_gemm, 1x1) reads it: 36 matrices, one per tile
// position e, each [tiles of this chunk x cin4] in NC4HW4 order, texel (e * cin4 + c4) * chunk + t.
// A node covers its tiles in chunks so that the scratch stays within one storage binding.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;

TENSOR_IN(0, X);  // input, NC4HW4
TENSOR_OUT_F32(1, v);  // fp32 under fp16 storage too: the transforms amplify rounding

layout(push_constant) uniform Push {
  int inH, inW, cin4;
  int tilesW, tilesPerImage;
  int tileBase, chunk;  // this chunk: tiles [tileBase, tileBase + chunk) counted over the batch
  int groupsX;
} p;

// One 1-D pass of B^T (rows of F(4x4, 3x3)'s input transform) over six values.
void bt(inout vec4 d[6]) {
  const vec4 d0 = d[0], d1 = d[1], d2 = d[2], d3 = d[3], d4 = d[4], d5 = d[5];
  d[0] = (4.0 * d0 - 5.0 * d2) + d4;
  d[1] = (d3 + d4) - 4.0 * (d1 + d2);
  d[2] = 4.0 * (d1 - d2) + (d4 - d3);
  d[3] = 2.0 * (d3 - d1) + (d4 - d2);
  d[4] = 2.0 * (d1 - d3) + (d4 - d2);
  d[5] = (4.0 * d1 - 5.0 * d3) + d5;
}

void main() {
  const int idx = FOLDED_INVOCATION;
  if (idx >= p.chunk * p.cin4) return;
  const int c4 = idx / p.chunk;
  const int t = idx - c4 * p.chunk;
  const int tile = p.tileBase + t;
  const int n = tile / p.tilesPerImage;
  const int ty = (tile - n * p.tilesPerImage) / p.tilesW;
  const int tx = tile - n * p.tilesPerImage - ty * p.tilesW;
  const int plane = p.inH * p.inW;
  const int base = (n * p.cin4 + c4) * plane;
  const int y0 = ty * 4 - 1, x0 = tx * 4 - 1;

  vec4 d[6][6];
  [[unroll]] for (int r = 0; r < 6; ++r) {
    const int iy = y0 + r;
    const bool rowOk = iy >= 0 && iy < p.inH;
    vec4 row[6];
    [[unroll]] for (int c = 0; c < 6; ++c) {
      const int ix = x0 + c;
      const bool ok = rowOk && ix >= 0 && ix < p.inW;
      const vec4 val = LOAD4(X, ok ? base + iy * p.inW + ix : 0);
      row[c] = ok ? val : vec4(0.0);
    }
    bt(row);  // along x: row[c] is now (d B)[r][c]
    [[unroll]] for (int c = 0; c < 6; ++c) d[c][r] = row[c];
  }
  const int stride = p.cin4 * p.chunk;
  [[unroll]] for (int c = 0; c < 6; ++c) {
    bt(d[c]);  // along y: d[c][r] is now (B^T d B)[r][c]
    [[unroll]] for (int r = 0; r < 6; ++r) STORE4_F32(v, (r * 6 + c) * stride + c4 * p.chunk + t, d[c][r]);
  }
}
