#version 450
// A window of an NC4HW4 image, with rows and columns outside it replicated from the edge:
// output (y, x) reads input (clamp(y + offsetY), clamp(x + offsetX)). Padding is a negative
// offset (replicate padding, IGEV's InputPadder), cropping a positive one that stays inside.
// A copy of whole texels, so the input's zero padding lanes carry over.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;  // output texels per invocation

TENSOR_IN(0, X);
TENSOR_OUT(1, y);

layout(push_constant) uniform Push {
  int total;  // output texels
  int inH, inW, outH, outW;
  int offsetY, offsetX;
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
    const int sy = clamp(oy + p.offsetY, 0, p.inH - 1), sx = clamp(ox + p.offsetX, 0, p.inW - 1);
    STORE4(y, i, LOAD4(X, (plane * p.inH + sy) * p.inW + sx));
  }
}
