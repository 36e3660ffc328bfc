#version 450
// IGEV's final upsampling over NC4HW4: per full-resolution pixel (X, Y), softmax over the 9
// logits (max-subtracted, e_k / sum), then the weighted sum of the zero-padded 3x3 window of
// SCALE * disp around (X / F, Y / F), k = 3 * (dy + 1) + (dx + 1). Sums run k = 0..8 from 0,
// PyTorch's order for a plane whose size is a multiple of 32 (every IGEV input). An
// invocation takes cells: the F pixels of an output row that share one window.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;  // cells (F output pixels of one row) per invocation
layout(constant_id = 2) const int F = 4;               // upsampling factor

TENSOR_IN_F32(0, DISP);    // {N, 1, h, w}
TENSOR_IN(1, LOGITS);  // {N, 9, F*h, F*w}: three texels per pixel
TENSOR_OUT_F32(2, outData);

layout(push_constant) uniform Push {
  int total;  // cells: N * F*h * w; a cell is the F pixels of one output row under one disparity pixel
  int h, w;   // disparity size; the output is F*h x F*w
  float scale;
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
    for (int t = 0; t < 9; ++t) {
      const int sy = y + t / 3 - 1, sx = x + t % 3 - 1;
      v[t] = 0.0;
      if (sy >= 0 && sy < p.h && sx >= 0 && sx < p.w) v[t] = p.scale * LOAD4_F32(DISP, (n * p.h + sy) * p.w + sx).x;
    }
    for (int j = 0; j < F; ++j) {
      const int pixel = Y * outW + x * F + j;
      const int base = 3 * n * plane + pixel;
      const vec4 l0 = LOAD4(LOGITS, base), l1 = LOAD4(LOGITS, base + plane);
      const float l8 = LOAD4(LOGITS, base + 2 * plane).x;
      const vec4 m4 = max(l0, l1);
      const float m = max(max(max(m4.x, m4.y), max(m4.z, m4.w)), l8);
      const vec4 e0 = exp(l0 - m), e1 = exp(l1 - m);
      const float e8 = exp(l8 - m);
      const float sum = 0.0 + e0.x + e0.y + e0.z + e0.w + e1.x + e1.y + e1.z + e1.w + e8;
      const float acc = 0.0 + v[0] * (e0.x / sum) + v[1] * (e0.y / sum) + v[2] * (e0.z / sum) + v[3] * (e0.w / sum) +
                        v[4] * (e1.x / sum) + v[5] * (e1.y / sum) + v[6] * (e1.z / sum) + v[7] * (e1.w / sum) +
                        v[8] * (e8 / sum);
      STORE4_F32(outData, n * plane + pixel, vec4(acc, 0.0, 0.0, 0.0));
    }
  }
}
