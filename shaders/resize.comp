#version 450
// Resize of an NC4HW4 tensor: bilinear (align_corners=True) or nearest. Where each output row
// and column reads, and with what weights, comes from a table the plan computed the way
// PyTorch's CPU kernel does (runtime/ops/resize_taps.hpp); this kernel only gathers and blends.
// The blend is PyTorch's NCHW one, fma(t0, wy0, t1 * wy1) with t = fma(a, wx0, b * wx1):
// GPUs fuse fma() and so reproduce it; lavapipe rounds each fma twice (about 1 ulp away).
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool NEAREST = false;
layout(constant_id = 2) const int PER_INVOCATION = 8;  // output texels per invocation

TENSOR_IN(0, X);
TENSOR_IN_F32(1, Taps);  // outH rows, then outW columns: (i0, i1, w0, w1)
TENSOR_OUT(2, y);

layout(push_constant) uniform Push {
  int total;  // output texels
  int inH, inW, outH, outW;
  int groupsX;     // the dispatch is folded into 2-D when it exceeds the x limit
  int firstPlane;  // this dispatch writes output planes from here on (large outputs are sliced)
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
    const int plane = p.firstPlane + i / (p.outW * p.outH);  // n * c4 + c4
    const int base = plane * p.inH * p.inW;
    const vec4 row = LOAD4_F32(Taps, oy);
    const vec4 col = LOAD4_F32(Taps, p.outH + ox);
    const int y0 = int(row.x) * p.inW, x0 = int(col.x);
    if (NEAREST) {
      STORE4(y, i, LOAD4(X, base + y0 + x0));
    } else {
      const int y1 = int(row.y) * p.inW, x1 = int(col.y);
      const vec4 t0 = fma(LOAD4(X, base + y0 + x0), vec4(col.z), LOAD4(X, base + y0 + x1) * col.w);
      const vec4 t1 = fma(LOAD4(X, base + y1 + x0), vec4(col.z), LOAD4(X, base + y1 + x1) * col.w);
      STORE4(y, i, fma(t0, vec4(row.z), t1 * row.w));
    }
  }
}
