#version 450
// IGEV's final upsampling over NC4HW4: per full-resolution pixel (X, Y), softmax over the 9
// logits (max-subtracted, e_k / sum), then the weighted sum of the zero-padded 3x3 window of
// SCALE * disp around (X / F, Y / F), k = 3 * (dy + 1) + (dx + 1). Sums run k = 0..8 from 0,
// PyTorch's order for a plane whose size is a multiple of 32 (every IGEV input). An
// invocation takes cells: the F pixels of an output row that share one window.
// CONVEX: RAFT-Stereo's convex upsampling, the same sums over logits that stay at the
// disparity's resolution, {N, 9*F*F, h, w}: tap k of sub-pixel (i, j) = (Y % F, X % F) is
// channel k*F*F + i*F + j.
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;  // cells (F output pixels of one row) per invocation
layout(constant_id = 2) const int F = 4;               // upsampling factor
layout(constant_id = 3) const bool CONVEX = false;     // the logits' layout (above)

TENSOR_IN_F32(0, DISP);    // {N, 1, h, w}
TENSOR_IN(1, LOGITS);  // {N, 9, F*h, F*w}: three texels per pixel; CONVEX: {N, 9*F*F, h, w}
TENSOR_OUT_F32(2, outData);

layout(push_constant) uniform Push {
  int total;  // cells: N * F*h * w; a cell is the F pixels of one output row under one disparity pixel
  int h, w;   // disparity size; the output is F*h x F*w
  float scale;
  int c4s;      // CONVEX: texels of the logits' channels, (9*F*F + 3) / 4
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int groupSize = int(gl_WorkGroupSize.x);
  const int group = FOLDED_GROUP;
  const int first = group * groupSize * PER_INVOCATION + int(gl_LocalInvocationID.x);
  const int outW = F * p.w, plane = F * p.h * outW;
  for (int k = 0; k < PER_INVOCATION; ++k) {
    const int i = first + k * groupSize;
    if (i >= p.total) return;
    const int x = i % p.w, Y = (i / p.w) % (F * p.h), n = i / (p.w * F * p.h);
    const int y = Y / F;
    // The window is shared by the cell's F pixels: fetched once.
    float v[9];
    [[unroll]] for (int t = 0; t < 9; ++t) {
      const int sy = y + t / 3 - 1, sx = x + t % 3 - 1;
      v[t] = 0.0;
      if (sy >= 0 && sy < p.h && sx >= 0 && sx < p.w) v[t] = p.scale * LOAD4_F32(DISP, (n * p.h + sy) * p.w + sx).x;
    }
    for (int j = 0; j < F; ++j) {
      const int pixel = Y * outW + x * F + j;
      float l[9];
      if (CONVEX) {
        const int sub = (Y - y * F) * F + j;
        [[unroll]] for (int t = 0; t < 9; ++t) {
          const int c = t * F * F + sub;
          l[t] = LOAD4(LOGITS, ((n * p.c4s + (c >> 2)) * p.h + y) * p.w + x)[c & 3];
        }
      } else {
        const int base = 3 * n * plane + pixel;
        const vec4 l0 = LOAD4(LOGITS, base), l1 = LOAD4(LOGITS, base + plane);
        [[unroll]] for (int t = 0; t < 4; ++t) {
          l[t] = l0[t];
          l[4 + t] = l1[t];
        }
        l[8] = LOAD4(LOGITS, base + 2 * plane).x;
      }
      float m = l[0];
      [[unroll]] for (int t = 1; t < 9; ++t) m = max(m, l[t]);
      float e[9];
      float sum = 0.0;
      [[unroll]] for (int t = 0; t < 9; ++t) {
        e[t] = exp(l[t] - m);
        sum += e[t];
      }
      float acc = 0.0;
      [[unroll]] for (int t = 0; t < 9; ++t) acc += v[t] * (e[t] / sum);
      STORE4_F32(outData, n * plane + pixel, vec4(acc, 0.0, 0.0, 0.0));
    }
  }
}
