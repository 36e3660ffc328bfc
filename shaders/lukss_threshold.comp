#version 450
// torch.quantile's tau = hi - (hi - lo) * c in double (its lerp for weights >= 0.5, c = 1 - weight)
// rounds to hi itself when (hi - lo) * c is at most half hi's double spacing below it. The plan
// runs this kernel only when c is small enough for that to be possible (theta * (n - 1) just
// below an integer). Then the anchors are U <= hi, so state[0] becomes hi's key.
// With E = exponent of |hi|, the test is exactly (hi - lo) 2^-E <= 2^-53 (1 + 2^-53) / c = K
// (halved when hi > 0 is a power of two: the spacing below it is half), K given as the float
// pair kHi + kLo; hi 2^-E - lo 2^-E is exact where it matters (Sterbenz), so is its difference
// with kHi. One invocation; hi = the next order statistic from lukss_next_partial's counts.
#extension GL_GOOGLE_include_directive : require
#include "lukss_key.glsl"

layout(local_size_x = 1) in;

layout(binding = 0) readonly buffer Hist { uint hist[]; };
layout(binding = 1) buffer State { uint state[]; };

layout(push_constant) uniform Push {
  int chunks;
  uint rank;  // lo's rank; hi is at rank + 1
  float kHi;
  float kLo;
} p;

bool finite(uint key) { return (floatBitsToUint(lukssValue(key)) & 0x7F800000u) != 0x7F800000u; }

void main() {
  const uint loKey = state[0];
  uint count = 0u, above = 0xFFFFFFFFu, any = 0u;
  for (int c = 0; c < p.chunks; ++c) {
    count += hist[3 * c];
    if (hist[3 * c + 2] != 0u) {
      above = min(above, hist[3 * c + 1]);
      any = 1u;
    }
  }
  // More keys <= lo than rank + 1: hi equals lo and nothing changes.
  if (count > p.rank + 1u || any == 0u || loKey == LUKSS_NAN_KEY || above == LUKSS_NAN_KEY) return;
  if (!finite(loKey) || !finite(above)) return;  // tau = lo (Graph::lukssAnchors)
  const float lo = lukssValue(loKey), hi = lukssValue(above);
  if (hi == 0.0) return;  // tau = -(hi - lo) c < 0
  int e;
  frexp(abs(hi), e);
  precise const float a = ldexp(hi, 1 - e), b = ldexp(lo, 1 - e);
  const bool powerOfTwo = hi > 0.0 && a == 1.0;
  const float kHi = powerOfTwo ? 0.5 * p.kHi : p.kHi, kLo = powerOfTwo ? 0.5 * p.kLo : p.kLo;
  precise const float excess = (a - b) - kHi;
  if (excess <= kLo) state[0] = above;
}
