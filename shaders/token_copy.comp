#version 450
// Token moves between images {B, C, h, w} and token matrices {B, C, 1, N}, both NC4HW4, so
// each is a copy of whole texels between planes of different lengths: output texel
// plane * outPlane + j takes the token texel (plane % c4) when j < prefix, else source texel
// plane * inPlane + skip + (j - prefix).
//   prependToken:  prefix 1, skip 0    (image plane index y * w + x -> token 1 + y * w + x)
//   tokensToImage: prefix 0, skip = the dropped leading tokens
// Copies keep the zero padding lanes of their sources.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int PER_INVOCATION = 8;  // output texels per invocation

TENSOR_IN(0, Src);
TENSOR_IN(1, Token);  // c4 texels (prependToken), else unused
TENSOR_OUT(2, outData);

layout(push_constant) uniform Push {
  int total;  // output texels
  int c4, inPlane, outPlane;
  int prefix, skip;
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int groupSize = int(gl_WorkGroupSize.x);
  const int group = FOLDED_GROUP;
  const int first = group * groupSize * PER_INVOCATION + int(gl_LocalInvocationID.x);
  for (int k = 0; k < PER_INVOCATION; ++k) {
    const int i = first + k * groupSize;
    if (i >= p.total) return;
    const int plane = i / p.outPlane;  // b * c4 + channel texel
    const int j = i - plane * p.outPlane;
    STORE4(outData, i, j < p.prefix ? LOAD4(Token, plane % p.c4)
                              : LOAD4(Src, plane * p.inPlane + p.skip + j - p.prefix));
  }
}
