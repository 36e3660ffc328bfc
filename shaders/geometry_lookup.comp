#version 450
// IGEV's Combined_Geo_Encoding_Volume lookup around the current disparity d of each pixel:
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

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int G = 8;       // groups of the geometry volume
layout(constant_id = 2) const int R = 4;       // radius
layout(constant_id = 3) const int LEVELS = 2;  // at most Graph::kGeometryMaxLevels (4)

const int TAPS = 2 * R + 1;
const int G4 = (G + 3) / 4;

layout(binding = 0) uniform samplerBuffer Geo;
layout(binding = 1) uniform samplerBuffer Corr;
layout(binding = 2) uniform samplerBuffer Disp;
layout(binding = 3) writeonly buffer Y { vec4 y[]; };

layout(push_constant) uniform Push {
  int total;  // pixels, n * h * w
  int W, H, D;
  int w4s;  // texels of the correlation's x2 channels
  int groupsX;  // the dispatch is folded into 2-D when it exceeds the x limit
} p;

// Level `level` value k of the 4 groups whose level-0 values for depth z are at base + z * stride:
// the pairwise tree written out per level, so that every value lives in a register.
vec4 pooledGeo(int base, int stride, int k, int level) {
  if (level == 0) return texelFetch(Geo, base + k * stride);
  if (level == 1) {
    const int z = base + 2 * k * stride;
    precise vec4 pooled = (texelFetch(Geo, z) + texelFetch(Geo, z + stride)) * 0.5;
    return pooled;
  }
  if (level == 2) {
    const int z = base + 4 * k * stride;
    precise vec4 a = (texelFetch(Geo, z) + texelFetch(Geo, z + stride)) * 0.5;
    precise vec4 b = (texelFetch(Geo, z + 2 * stride) + texelFetch(Geo, z + 3 * stride)) * 0.5;
    precise vec4 pooled = (a + b) * 0.5;
    return pooled;
  }
  const int z = base + 8 * k * stride;
  precise vec4 a = (texelFetch(Geo, z) + texelFetch(Geo, z + stride)) * 0.5;
  precise vec4 b = (texelFetch(Geo, z + 2 * stride) + texelFetch(Geo, z + 3 * stride)) * 0.5;
  precise vec4 c = (texelFetch(Geo, z + 4 * stride) + texelFetch(Geo, z + 5 * stride)) * 0.5;
  precise vec4 e = (texelFetch(Geo, z + 6 * stride) + texelFetch(Geo, z + 7 * stride)) * 0.5;
  precise vec4 ab = (a + b) * 0.5;
  precise vec4 ce = (c + e) * 0.5;
  precise vec4 pooled = (ab + ce) * 0.5;
  return pooled;
}

// Level `level` value k of a correlation row whose level-0 value x2 is lane x2 % 4 of texel
// base + (x2 / 4) * stride. Up to level 2 the 2^level values share one texel.
float pooledCorr(int base, int stride, int k, int level) {
  if (level == 0) return texelFetch(Corr, base + (k >> 2) * stride)[k & 3];
  if (level == 1) {
    const vec4 t = texelFetch(Corr, base + (k >> 1) * stride);
    const vec2 pair = (k & 1) == 0 ? t.xy : t.zw;
    precise float pooled = (pair.x + pair.y) * 0.5;
    return pooled;
  }
  if (level == 2) {
    const vec4 t = texelFetch(Corr, base + k * stride);
    precise float pooled = ((t.x + t.y) * 0.5 + (t.z + t.w) * 0.5) * 0.5;
    return pooled;
  }
  const vec4 t = texelFetch(Corr, base + 2 * k * stride);
  const vec4 u = texelFetch(Corr, base + (2 * k + 1) * stride);
  precise float pooled = (((t.x + t.y) * 0.5 + (t.z + t.w) * 0.5) * 0.5 + ((u.x + u.y) * 0.5 + (u.z + u.w) * 0.5) * 0.5) * 0.5;
  return pooled;
}

// floor(pos) as an int, clamped first so that a wild disparity stays defined (both taps read 0).
int tapIndex(float l, int length) { return int(clamp(l, -2.0, float(length) + 1.0)); }

const int OUT_VALUES = LEVELS * TAPS * (G + 1);
const int OUT4 = (OUT_VALUES + 3) / 4;

void main() {
  const int i = (int(gl_WorkGroupID.y) * p.groupsX + int(gl_WorkGroupID.x)) * int(gl_WorkGroupSize.x) +
                int(gl_LocalInvocationID.x);
  if (i >= p.total) return;
  const int plane = p.H * p.W;
  const int n = i / plane, pixel = i - n * plane;
  const int x = pixel % p.W;
  const float d = texelFetch(Disp, i).x;
  const int corrBase = n * p.w4s * plane + pixel;

  // Every index below is a compile-time constant once the loops unroll, so the values stay in
  // registers (a dynamically indexed array would live in memory on lavapipe).
  float values[OUT4 * 4];
  [[unroll]] for (int k = OUT_VALUES; k < OUT4 * 4; ++k) values[k] = 0.0;  // padding lanes

  [[unroll]] for (int level = 0; level < LEVELS; ++level) {
    const int offset = level * TAPS * (G + 1);
    const float inv = 1.0 / float(1 << level);
    precise const float dl = d * inv;
    const int geoLength = p.D >> level, corrLength = p.W >> level;

    [[unroll]] for (int tap = 0; tap < TAPS; ++tap) {
      precise const float pos = dl + float(tap - R);
      const float l = floor(pos);
      precise const float f = pos - l;
      const int k = tapIndex(l, geoLength);
      const bool in0 = k >= 0 && k < geoLength, in1 = k + 1 >= 0 && k + 1 < geoLength;
      [[unroll]] for (int g4 = 0; g4 < G4; ++g4) {
        const int base = (n * G4 + g4) * p.D * plane + pixel;
        const vec4 read0 = pooledGeo(base, plane, in0 ? k : 0, level);
        const vec4 read1 = pooledGeo(base, plane, in1 ? k + 1 : 0, level);
        const vec4 v0 = in0 ? read0 : vec4(0.0);
        const vec4 v1 = in1 ? read1 : vec4(0.0);
        precise const vec4 blended = v0 * (1.0 - f) + v1 * f;
        [[unroll]] for (int lane = 0; lane < 4; ++lane)
          if (4 * g4 + lane < G) values[offset + (4 * g4 + lane) * TAPS + tap] = blended[lane];
      }
    }

    precise const float xl = float(x) * inv - dl;
    [[unroll]] for (int tap = 0; tap < TAPS; ++tap) {
      precise const float pos = xl + float(tap - R);
      const float l = floor(pos);
      precise const float f = pos - l;
      const int k = tapIndex(l, corrLength);
      const bool in0 = k >= 0 && k < corrLength, in1 = k + 1 >= 0 && k + 1 < corrLength;
      const float read0 = pooledCorr(corrBase, plane, in0 ? k : 0, level);
      const float read1 = pooledCorr(corrBase, plane, in1 ? k + 1 : 0, level);
      const float v0 = in0 ? read0 : 0.0;
      const float v1 = in1 ? read1 : 0.0;
      precise const float blended = v0 * (1.0 - f) + v1 * f;
      values[offset + G * TAPS + tap] = blended;
    }
  }

  const int outBase = n * OUT4 * plane + pixel;
  [[unroll]] for (int t = 0; t < OUT4; ++t)
    y[outBase + t * plane] = vec4(values[4 * t], values[4 * t + 1], values[4 * t + 2], values[4 * t + 3]);
}
