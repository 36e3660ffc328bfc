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
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"
//
// Each invocation computes a block of XPI consecutive x by DPI consecutive disparities, which
// needs the right features at only XPI + DPI - 1 positions: each right texel is read once for
// up to DPI outputs instead of once per output (texel reads are what this kernel costs).

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int CPG = 12;  // channels per group
layout(constant_id = 2) const int DPI = 8;   // disparities per invocation
layout(constant_id = 3) const int XPI = 4;   // consecutive x per invocation

const int SPAN = XPI + DPI - 1;  // right positions x - z that a block reads

TENSOR_IN(0, L);
TENSOR_IN(1, R);
TENSOR_OUT(2, v);

layout(push_constant) uniform Push {
  int total;  // invocations
  int W, H, D;
  int chunks;    // ceil(D / DPI)
  int g4s, c4s;  // texels of groups (output) and of channels (input)
  int groupsX;   // the dispatch is folded into 2-D when it exceeds the x limit
  int xBlocks;   // ceil(W / XPI)
} p;

// Input texel c4 at the block's positions: XPI left ones from x0 and SPAN right ones from first,
// read at clamped positions; texels past the input's channels read as zero.
void loadTexel(int c4, int row, int plane, int x0, int first, out vec4 l[XPI], out vec4 r[SPAN]) {
  const bool present = c4 < p.c4s;
  const int texel = row + min(c4, p.c4s - 1) * plane;
  [[unroll]] for (int a = 0; a < XPI; ++a) {
    const vec4 read = LOAD4(L, texel + min(x0 + a, p.W - 1));
    l[a] = present ? read : vec4(0.0);
  }
  [[unroll]] for (int m = 0; m < SPAN; ++m) {
    const vec4 read = LOAD4(R, texel + clamp(first + m, 0, p.W - 1));
    r[m] = present ? read : vec4(0.0);
  }
}

void main() {
  const int i = FOLDED_INVOCATION;
  if (i >= p.total) return;
  // x blocks fastest, so neighbouring invocations write neighbouring texels.
  const int x0 = (i % p.xBlocks) * XPI;
  int t = i / p.xBlocks;
  const int y = t % p.H;
  t /= p.H;
  const int z0 = (t % p.chunks) * DPI;
  t /= p.chunks;
  const int g4 = t % p.g4s;
  const int n = t / p.g4s;
  const int plane = p.H * p.W;
  const int row = n * p.c4s * plane + y * p.W;
  const int first = x0 - z0 - (DPI - 1);  // right position of span entry 0

  // Summed texel by texel of the group span, in channel order for every output. Each sum
  // starts from its first product, not from 0 + it, so that a -0 stays -0 whichever way a
  // compiler treats 0 + x. Reads are unconditional at clamped positions; the values at
  // positions outside the row only reach outputs that are x < z zeros or not written.
  vec4 sum[XPI * DPI];
  if (CPG % 4 == 0) {
    // Each texel of the span then holds channels of one group alone, texel k of group k / (CPG / 4):
    // a loop over a group's texels keeps that group's lane of the sums at a compile-time position
    // without unrolling the whole span. The same sums in the same order as below, in a third of
    // the code at CPG = 12, which is what lavapipe spends its pipeline creation on (385-483 ms
    // for this shader alone, unrolled, at IGEV's CPG = 12).
    // Zeroed only so that the first product's select below reads a defined value.
    [[unroll]] for (int e = 0; e < XPI * DPI; ++e) sum[e] = vec4(0.0);
    [[unroll]] for (int g = 0; g < 4; ++g) {
      [[dont_unroll]] for (int gt = 0; gt < CPG / 4; ++gt) {
        vec4 l[XPI], r[SPAN];
        loadTexel(g4 * CPG + g * (CPG / 4) + gt, row, plane, x0, first, l, r);
        [[unroll]] for (int a = 0; a < XPI; ++a)
          [[unroll]] for (int b = 0; b < DPI; ++b)
            [[unroll]] for (int lane = 0; lane < 4; ++lane) {
              const float product = l[a][lane] * r[a - b + DPI - 1][lane];
              const float before = sum[a * DPI + b][g];
              sum[a * DPI + b][g] = gt == 0 && lane == 0 ? product : before + product;
            }
      }
    }
  } else {
    [[unroll]] for (int k = 0; k < CPG; ++k) {
      vec4 l[XPI], r[SPAN];
      loadTexel(g4 * CPG + k, row, plane, x0, first, l, r);
      // Local channel j = 4k + lane belongs to lane j / CPG of the output texel.
      [[unroll]] for (int a = 0; a < XPI; ++a)
        [[unroll]] for (int b = 0; b < DPI; ++b)
          [[unroll]] for (int lane = 0; lane < 4; ++lane) {
            const int j = 4 * k + lane;
            const float product = l[a][lane] * r[a - b + DPI - 1][lane];
            if (j % CPG == 0) sum[a * DPI + b][j / CPG] = product;
            else sum[a * DPI + b][j / CPG] += product;
          }
    }
  }

  const int outBase = (n * p.g4s + g4) * p.D * plane + y * p.W;
  [[unroll]] for (int a = 0; a < XPI; ++a)
    [[unroll]] for (int b = 0; b < DPI; ++b) {
      const int x = x0 + a, z = z0 + b;
      if (x < p.W && z < p.D) STORE4(v, outBase + z * plane + x, x >= z ? sum[a * DPI + b] / float(CPG) : vec4(0.0));
    }
}
