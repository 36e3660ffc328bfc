#version 450
// avg_pool2d over NC4HW4 with count_include_pad=True: the sum of the window's taps inside the
// image (rows, then columns, as PyTorch's CPU kernel adds them), divided by KERNEL * KERNEL.
// Padding lanes of the input are zero, so those of the output are too.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;  // output texels per invocation
layout(constant_id = 2) const int KERNEL = 3;
layout(constant_id = 3) const int STRIDE = 2;
layout(constant_id = 4) const int PAD = 1;

TENSOR_IN(0, X);
TENSOR_OUT(1, y);

layout(push_constant) uniform Push {
  int total;  // output texels
  int inH, inW, outH, outW;
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int groupSize = int(gl_WorkGroupSize.x);
  const int group = FOLDED_GROUP;
  const int first = group * groupSize * PER_INVOCATION + int(gl_LocalInvocationID.x);
  for (int k = 0; k < PER_INVOCATION; ++k) {
    const int i = first + k * groupSize;
    if (i >= p.total) return;
    const int ox = i % p.outW;
    const int oy = (i / p.outW) % p.outH;
    const int plane = i / (p.outW * p.outH);  // n * C4 + c4
    const int y0 = oy * STRIDE - PAD, x0 = ox * STRIDE - PAD;
    vec4 sum = vec4(0.0);
    for (int ky = 0; ky < KERNEL; ++ky) {
      const int iy = y0 + ky;
      if (iy < 0 || iy >= p.inH) continue;
      for (int kx = 0; kx < KERNEL; ++kx) {
        const int ix = x0 + kx;
        if (ix < 0 || ix >= p.inW) continue;
        sum += LOAD4(X, (plane * p.inH + iy) * p.inW + ix);
      }
    }
    STORE4(y, i, sum / float(KERNEL * KERNEL));
  }
}
