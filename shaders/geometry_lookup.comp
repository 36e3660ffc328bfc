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
const int MAX_POOLED = 8;  // 2^(max levels - 1) level-0 values behind one pooled value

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

// Output packing: values arrive in channel order and leave 4 to a texel.
vec4 pending = vec4(0.0);
int filled = 0;
int outTexel;
int outStride;

void emit(float v) {
  pending[filled] = v;
  if (++filled == 4) {
    y[outTexel] = pending;
    outTexel += outStride;
    pending = vec4(0.0);
    filled = 0;
  }
}

// Level `level` value k of the 4 groups whose level-0 values for depth z are at base + z * stride.
vec4 pooledGeo(int base, int stride, int k, int level) {
  precise vec4 v[MAX_POOLED];
  const int count = 1 << level;
  [[unroll]] for (int t = 0; t < count; ++t) v[t] = texelFetch(Geo, base + (k * count + t) * stride);
  [[unroll]] for (int width = count / 2; width >= 1; width /= 2)
    [[unroll]] for (int t = 0; t < width; ++t) v[t] = (v[2 * t] + v[2 * t + 1]) * 0.5;
  return v[0];
}

// Level `level` value k of a correlation row whose level-0 value x2 is lane x2 % 4 of texel
// base + (x2 / 4) * stride.
float pooledCorr(int base, int stride, int k, int level) {
  precise float v[MAX_POOLED];
  const int count = 1 << level;
  [[unroll]] for (int t = 0; t < count; ++t) {
    const int x2 = k * count + t;
    v[t] = texelFetch(Corr, base + (x2 >> 2) * stride)[x2 & 3];
  }
  [[unroll]] for (int width = count / 2; width >= 1; width /= 2)
    [[unroll]] for (int t = 0; t < width; ++t) v[t] = (v[2 * t] + v[2 * t + 1]) * 0.5;
  return v[0];
}

// floor(pos) as an int, clamped first so that a wild disparity stays defined (both taps read 0).
int tapIndex(float l, int length) { return int(clamp(l, -2.0, float(length) + 1.0)); }

void main() {
  const int i = (int(gl_WorkGroupID.y) * p.groupsX + int(gl_WorkGroupID.x)) * int(gl_WorkGroupSize.x) +
                int(gl_LocalInvocationID.x);
  if (i >= p.total) return;
  const int plane = p.H * p.W;
  const int n = i / plane, pixel = i - n * plane;
  const int x = pixel % p.W;
  const float d = texelFetch(Disp, i).x;
  const int outC4 = (LEVELS * TAPS * (G + 1) + 3) / 4;
  outTexel = n * outC4 * plane + pixel;
  outStride = plane;
  const int corrBase = n * p.w4s * plane + pixel;

  [[unroll]] for (int level = 0; level < LEVELS; ++level) {
    const float inv = 1.0 / float(1 << level);
    precise const float dl = d * inv;
    const int geoLength = p.D >> level, corrLength = p.W >> level;

    precise vec4 geo[G4 * TAPS];
    [[unroll]] for (int g4 = 0; g4 < G4; ++g4) {
      const int base = (n * G4 + g4) * p.D * plane + pixel;
      [[unroll]] for (int tap = 0; tap < TAPS; ++tap) {
        precise const float pos = dl + float(tap - R);
        const float l = floor(pos);
        precise const float f = pos - l;
        const int k = tapIndex(l, geoLength);
        const bool in0 = k >= 0 && k < geoLength, in1 = k + 1 >= 0 && k + 1 < geoLength;
        const vec4 v0 = in0 ? pooledGeo(base, plane, in0 ? k : 0, level) : vec4(0.0);
        const vec4 v1 = in1 ? pooledGeo(base, plane, in1 ? k + 1 : 0, level) : vec4(0.0);
        geo[g4 * TAPS + tap] = v0 * (1.0 - f) + v1 * f;
      }
    }
    [[unroll]] for (int c = 0; c < G; ++c)
      [[unroll]] for (int tap = 0; tap < TAPS; ++tap) emit(geo[(c >> 2) * TAPS + tap][c & 3]);

    precise const float xl = float(x) * inv - dl;
    [[unroll]] for (int tap = 0; tap < TAPS; ++tap) {
      precise const float pos = xl + float(tap - R);
      const float l = floor(pos);
      precise const float f = pos - l;
      const int k = tapIndex(l, corrLength);
      const bool in0 = k >= 0 && k < corrLength, in1 = k + 1 >= 0 && k + 1 < corrLength;
      const float v0 = in0 ? pooledCorr(corrBase, plane, in0 ? k : 0, level) : 0.0;
      const float v1 = in1 ? pooledCorr(corrBase, plane, in1 ? k + 1 : 0, level) : 0.0;
      precise const float blended = v0 * (1.0 - f) + v1 * f;
      emit(blended);
    }
  }
  if (filled > 0) y[outTexel] = pending;  // the last texel's padding lanes stay zero
}
