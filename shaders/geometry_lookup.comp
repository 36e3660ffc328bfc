#version 450
// IGEV's Combined_Geo_Encoding_Volume lookup around the current disparity d of each pixel
// (with G = 0 groups, RAFT-Stereo's CorrBlock1D lookup: the correlation alone, Geo unread):
//   geo  NC4DHW4 {N, G, D, H, W} (4 groups per texel), corr NC4HW4 {N, W, H, W} (4 x2 per
//   texel), disp {N, 1, H, W} -> NC4HW4 {N, LEVELS * TAPS * (G + 1), H, W}, per level i
//   geo_i (channel c * TAPS + tap) then corr_i (TAPS), TAPS = 2R + 1, j = tap - R:
//   geo_i[c, tap] = lerp0(G_i[c, :], d / 2^i + j), corr_i[tap] = lerp0(C_i[:], (x / 2^i - d / 2^i) + j)
// with lerp0(v, p) = v[l] (1 - f) + v[l + 1] f, l = floor(p), f = p - l, zero outside [0, L_i - 1].
//
// Level i of a pyramid is avg_pool1d(2, 2) applied i times: a value of it is the pairwise tree
// (v[2k] + v[2k + 1]) / 2 over 2^i level-0 values, which this kernel evaluates in the same
// order at each tap it reads (x * 0.5 and x / 2 round alike), so no pyramid is ever stored.
// Each tap computes its own floor and fraction from its own fp32 position, as PyTorch does:
// d / 2^i + j can round across an integer, so taps are not a shifted copy of tap 0.
// Multiplying by 2^-i is exact, hence equal to PyTorch's division by 2^i. The arithmetic is
// `precise`, so the compiler may not reassociate (x - d) + j into x + (j - d) and the like.
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int G = 8;       // groups of the geometry volume
layout(constant_id = 2) const int R = 4;       // radius
layout(constant_id = 3) const int LEVELS = 2;  // at most Graph::kGeometryMaxLevels (4)

const int TAPS = 2 * R + 1;
const int G4 = (G + 3) / 4;
const int G4_ARRAY = G4 > 0 ? G4 : 1;  // an array needs a length; with G = 0 no loop touches it

TENSOR_IN(0, Geo);
TENSOR_IN(1, Corr);
TENSOR_IN_F32(2, Disp);
TENSOR_OUT(3, y);

layout(push_constant) uniform Push {
  int total;  // pixels, n * h * w
  int W, H, D;
  int w4s;  // texels of the correlation's x2 channels
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

// One avg_pool1d(2, 2) step.
float pair(float a, float b) {
  precise float pooled = (a + b) * 0.5;
  return pooled;
}
vec4 pair(vec4 a, vec4 b) {
  precise vec4 pooled = (a + b) * 0.5;
  return pooled;
}

// Level `level` value k of the 4 groups whose level-0 values for depth z are at base + z * stride:
// the pairwise tree written out per level, so that every value lives in a register.
vec4 pooledGeo(int base, int stride, int k, int level) {
  const int z = base + (k << level) * stride;
  if (level == 0) return LOAD4(Geo, z);
  const vec4 a = pair(LOAD4(Geo, z), LOAD4(Geo, z + stride));
  if (level == 1) return a;
  const vec4 b = pair(LOAD4(Geo, z + 2 * stride), LOAD4(Geo, z + 3 * stride));
  if (level == 2) return pair(a, b);
  const vec4 c = pair(LOAD4(Geo, z + 4 * stride), LOAD4(Geo, z + 5 * stride));
  const vec4 e = pair(LOAD4(Geo, z + 6 * stride), LOAD4(Geo, z + 7 * stride));
  return pair(pair(a, b), pair(c, e));
}

// Taps read a window of WINDOW consecutive pooled values, each read once: tap j's floor lies
// within one of floor(pos) + j (one fp32 rounding of pos + j), so with the window starting at
// floor(pos) - R - 1, tap j's pair sits at window offset j, j + 1 or j + 2.
const int WINDOW = TAPS + 3;
const int MAX_VALUES = WINDOW << (LEVELS - 1);  // level-0 values behind the deepest window
const int MAX_TEXELS = (MAX_VALUES + 6) / 4;     // texels holding them at any alignment

// The clamp binds only where every tap reads outside the pyramid (then all are zero).
int windowStart(float pos, int length) {
  return int(clamp(floor(pos), -float(TAPS + 4), float(length + TAPS + 4))) - R - 1;
}

// floor(pos) as an int, clamped first so that a wild disparity stays defined (both taps read 0).
int tapIndex(float l, int length) { return int(clamp(l, -2.0, float(length) + 1.0)); }

const int OUT_VALUES = LEVELS * TAPS * (G + 1);
const int OUT4 = (OUT_VALUES + 3) / 4;

void main() {
  const int i = FOLDED_INVOCATION;
  if (i >= p.total) return;
  const int plane = p.H * p.W;
  const int n = i / plane, pixel = i - n * plane;
  const int x = pixel % p.W;
  const float d = LOAD4_F32(Disp, i).x;
  const int corrBase = n * p.w4s * plane + pixel;

  // Every array index below is a compile-time constant once the loops unroll (loop bounds never
  // depend on the level; guards do), so the values stay in registers: a dynamically indexed
  // array would live in memory on lavapipe. Reads are unconditional at clamped indices, and a
  // tap that falls outside the pyramid selects zero.
  float values[OUT4 * 4];
  [[unroll]] for (int k = OUT_VALUES; k < OUT4 * 4; ++k) values[k] = 0.0;  // padding lanes

  [[unroll]] for (int level = 0; level < LEVELS; ++level) {
    const int offset = level * TAPS * (G + 1);
    const float inv = 1.0 / float(1 << level);
    precise const float dl = d * inv;
    const int geoLength = p.D >> level, corrLength = p.W >> level;

    const int geoStart = windowStart(dl, geoLength);
    vec4 geoWindow[G4_ARRAY * WINDOW];
    [[unroll]] for (int g4 = 0; g4 < G4; ++g4) {
      const int base = (n * G4 + g4) * p.D * plane + pixel;
      [[unroll]] for (int m = 0; m < WINDOW; ++m)
        geoWindow[g4 * WINDOW + m] = pooledGeo(base, plane, clamp(geoStart + m, 0, geoLength - 1), level);
    }
    [[unroll]] for (int tap = 0; tap < TAPS; ++tap) {
      precise const float pos = dl + float(tap - R);
      const float l = floor(pos);
      precise const float f = pos - l;
      const int k = tapIndex(l, geoLength);
      const bool in0 = k >= 0 && k < geoLength, in1 = k + 1 >= 0 && k + 1 < geoLength;
      const int shift = k - (geoStart + 1 + tap);  // -1, 0 or 1 wherever in0 or in1
      [[unroll]] for (int g4 = 0; g4 < G4; ++g4) {
        const int w = g4 * WINDOW + tap;
        const vec4 read0 = shift < 0 ? geoWindow[w] : shift == 0 ? geoWindow[w + 1] : geoWindow[w + 2];
        const vec4 read1 = shift < 0 ? geoWindow[w + 1] : shift == 0 ? geoWindow[w + 2] : geoWindow[w + 3];
        const vec4 v0 = in0 ? read0 : vec4(0.0);
        const vec4 v1 = in1 ? read1 : vec4(0.0);
        precise const vec4 blended = v0 * (1.0 - f) + v1 * f;
        [[unroll]] for (int lane = 0; lane < 4; ++lane)
          if (4 * g4 + lane < G) values[offset + (4 * g4 + lane) * TAPS + tap] = blended[lane];
      }
    }

    // The correlation packs 4 x2 per texel: the window's level-0 values are whole texels,
    // shifted by the window's alignment (0 to 3 lanes at level 0, 0 or 2 at level 1, none deeper).
    precise const float xl = float(x) * inv - dl;
    const int corrStart = windowStart(xl, corrLength);
    const int first = corrStart * (1 << level);  // level-0 x2 of the window's first value
    const int firstTexel = first >> 2, align = first & 3;
    const int count = WINDOW << level;
    const int texels = (count + (level >= 2 ? 0 : 3) + 3) / 4;
    float lanes[MAX_TEXELS * 4];
    [[unroll]] for (int t = 0; t < MAX_TEXELS; ++t) {
      if (t < texels) {
        const vec4 v = LOAD4(Corr, corrBase + clamp(firstTexel + t, 0, p.w4s - 1) * plane);
        [[unroll]] for (int lane = 0; lane < 4; ++lane) lanes[4 * t + lane] = v[lane];
      }
    }
    float level0[MAX_VALUES];
    [[unroll]] for (int q = 0; q < MAX_VALUES; ++q) {
      if (q < count) {
        float v = lanes[q];
        [[unroll]] for (int a = 1; a < 4; ++a)
          if (level == 0 || (level == 1 && a == 2)) v = align == a ? lanes[q + a] : v;
        level0[q] = v;
      }
    }
    float corrWindow[WINDOW];
    [[unroll]] for (int m = 0; m < WINDOW; ++m) {
      const int b = m << level;
      if (level == 0) corrWindow[m] = level0[b];
      else if (level == 1) corrWindow[m] = pair(level0[b], level0[b + 1]);
      else if (level == 2)
        corrWindow[m] = pair(pair(level0[b], level0[b + 1]), pair(level0[b + 2], level0[b + 3]));
      else
        corrWindow[m] = pair(pair(pair(level0[b], level0[b + 1]), pair(level0[b + 2], level0[b + 3])),
                             pair(pair(level0[b + 4], level0[b + 5]), pair(level0[b + 6], level0[b + 7])));
    }
    [[unroll]] for (int tap = 0; tap < TAPS; ++tap) {
      precise const float pos = xl + float(tap - R);
      const float l = floor(pos);
      precise const float f = pos - l;
      const int k = tapIndex(l, corrLength);
      const bool in0 = k >= 0 && k < corrLength, in1 = k + 1 >= 0 && k + 1 < corrLength;
      const int shift = k - (corrStart + 1 + tap);
      const float read0 = shift < 0 ? corrWindow[tap] : shift == 0 ? corrWindow[tap + 1] : corrWindow[tap + 2];
      const float read1 = shift < 0 ? corrWindow[tap + 1] : shift == 0 ? corrWindow[tap + 2] : corrWindow[tap + 3];
      const float v0 = in0 ? read0 : 0.0;
      const float v1 = in1 ? read1 : 0.0;
      precise const float blended = v0 * (1.0 - f) + v1 * f;
      values[offset + G * TAPS + tap] = blended;
    }
  }

  const int outBase = n * OUT4 * plane + pixel;
  [[unroll]] for (int t = 0; t < OUT4; ++t)
    STORE4(y, outBase + t * plane, vec4(values[4 * t], values[4 * t + 1], values[4 * t + 2], values[4 * t + 3]));
}
