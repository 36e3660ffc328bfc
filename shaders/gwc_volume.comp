#version 450
// Group-wise correlation volume (IGEV build_gwc_volume) of NC4HW4 features into an NC4DHW4
// volume: V[g, z, y, x] = (sum over the group's CPG channels, in channel order, of
// L[c, y, x] * R[c, y, x - z]) / CPG, and 0 for x < z.
//
// An output texel holds groups 4 g4 .. 4 g4 + 3, whose channels [4 g4 CPG, 4 (g4 + 1) CPG)
// are exactly input texels [g4 CPG, (g4 + 1) CPG): the span is texel-aligned whatever CPG is,
// so the invocation loads it once and every lane's channels sit at compile-time positions.
// Texels past the input's channels read as zero, and so do its padding lanes, which makes the
// output's padding lanes (groups past the last) 0 / CPG = 0 with no masking.
#extension GL_EXT_control_flow_attributes : require

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int CPG = 12;  // channels per group
layout(constant_id = 2) const int DPI = 8;   // disparities per invocation

layout(binding = 0) uniform samplerBuffer L;
layout(binding = 1) uniform samplerBuffer R;
layout(binding = 2) writeonly buffer V { vec4 v[]; };

layout(push_constant) uniform Push {
  int total;  // invocations
  int W, H, D;
  int chunks;    // ceil(D / DPI)
  int g4s, c4s;  // texels of groups (output) and of channels (input)
  int groupsX;   // the dispatch is folded into 2-D when it exceeds the x limit
} p;

void main() {
  const int i = (int(gl_WorkGroupID.y) * p.groupsX + int(gl_WorkGroupID.x)) * int(gl_WorkGroupSize.x) +
                int(gl_LocalInvocationID.x);
  if (i >= p.total) return;
  // x fastest, so neighbouring invocations write neighbouring texels.
  const int x = i % p.W;
  int t = i / p.W;
  const int y = t % p.H;
  t /= p.H;
  const int chunk = t % p.chunks;
  t /= p.chunks;
  const int g4 = t % p.g4s;
  const int n = t / p.g4s;
  const int plane = p.H * p.W;

  const int row = n * p.c4s * plane + y * p.W;
  vec4 l[CPG];
  [[unroll]] for (int k = 0; k < CPG; ++k) {
    const int c4 = g4 * CPG + k;
    l[k] = c4 < p.c4s ? texelFetch(L, row + c4 * plane + x) : vec4(0.0);
  }

  const int z0 = chunk * DPI;
  const int outBase = (n * p.g4s + g4) * p.D * plane + y * p.W + x;
  for (int z = z0; z < min(z0 + DPI, p.D); ++z) {
    vec4 r = vec4(0.0);
    if (x >= z) {
      vec4 sum = vec4(0.0);
      [[unroll]] for (int k = 0; k < CPG; ++k) {
        const int c4 = g4 * CPG + k;
        const vec4 rt = c4 < p.c4s ? texelFetch(R, row + c4 * plane + x - z) : vec4(0.0);
        // Local channel j = 4k + lane belongs to lane j / CPG of the output texel. Each sum
        // starts from its first product, not from 0 + it, so that a -0 stays -0 whichever way
        // a compiler treats 0 + x.
        [[unroll]] for (int lane = 0; lane < 4; ++lane) {
          const int j = 4 * k + lane;
          const float product = l[k][lane] * rt[lane];
          if (j % CPG == 0) sum[j / CPG] = product;
          else sum[j / CPG] += product;
        }
      }
      r = sum / float(CPG);
    }
    v[outBase + z * plane] = r;
  }
}
