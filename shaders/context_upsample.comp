#version 450
// IGEV's final upsampling over NC4HW4: per full-resolution pixel (X, Y), softmax over the 9
// logits (max-subtracted, e_k / sum), then the weighted sum of the zero-padded 3x3 window of
// SCALE * disp around (X / F, Y / F), k = 3 * (dy + 1) + (dx + 1). Sums run k = 0..8 from 0,
// PyTorch's order for a plane whose size is a multiple of 32 (every IGEV input).
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;  // output pixels per invocation
layout(constant_id = 2) const int F = 4;               // upsampling factor

layout(binding = 0) uniform samplerBuffer DISP;    // {N, 1, h, w}
layout(binding = 1) uniform samplerBuffer LOGITS;  // {N, 9, F*h, F*w}: three texels per pixel
layout(binding = 2) writeonly buffer Out { vec4 outData[]; };

layout(push_constant) uniform Push {
  int total;  // output pixels (= texels: one channel)
  int h, w;   // disparity size; the output is F*h x F*w
  float scale;
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int groupSize = int(gl_WorkGroupSize.x);
  const int group = int(gl_WorkGroupID.y) * p.groupsX + int(gl_WorkGroupID.x);
  const int first = group * groupSize * PER_INVOCATION + int(gl_LocalInvocationID.x);
  const int outW = F * p.w, plane = F * p.h * outW;
  for (int k = 0; k < PER_INVOCATION; ++k) {
    const int i = first + k * groupSize;
    if (i >= p.total) return;
    const int n = i / plane, pixel = i - n * plane;
    const int X = pixel % outW, Y = pixel / outW;
    const int base = 3 * n * plane + pixel;
    const vec4 l0 = texelFetch(LOGITS, base), l1 = texelFetch(LOGITS, base + plane);
    const float l8 = texelFetch(LOGITS, base + 2 * plane).x;
    const vec4 m4 = max(l0, l1);
    const float m = max(max(max(m4.x, m4.y), max(m4.z, m4.w)), l8);
    const vec4 e0 = exp(l0 - m), e1 = exp(l1 - m);
    const float e8 = exp(l8 - m);
    const float sum = 0.0 + e0.x + e0.y + e0.z + e0.w + e1.x + e1.y + e1.z + e1.w + e8;
    float e[9] = float[9](e0.x, e0.y, e0.z, e0.w, e1.x, e1.y, e1.z, e1.w, e8);
    const int x = X / F, y = Y / F;
    float acc = 0.0;
    for (int t = 0; t < 9; ++t) {
      const int sy = y + t / 3 - 1, sx = x + t % 3 - 1;
      float v = 0.0;
      if (sy >= 0 && sy < p.h && sx >= 0 && sx < p.w) v = p.scale * texelFetch(DISP, (n * p.h + sy) * p.w + sx).x;
      acc += v * (e[t] / sum);
    }
    outData[i] = vec4(acc, 0.0, 0.0, 0.0);
  }
}
