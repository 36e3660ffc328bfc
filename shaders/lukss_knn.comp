#version 450
// LU-KSS's anchor graph, one invocation per pixel of U {1, 1, H, W}: anchors are pixels whose key
// is <= state[0] (lukss_select's order statistic). An anchor lists its K nearest other anchors
// (a non-anchor its K nearest anchors when NON_ANCHOR_KNN), ordered by (squared distance, pixel
// index) with integer keys, so ties go by (distance, y, x). The search walks square rings of
// Chebyshev radius r = 1, 2, ... around the pixel; every pixel on ring r or beyond is at squared
// distance >= r*r, so once K are held and the K-th is nearer than r*r, no later ring can change
// the list: the result is the exact K nearest. Output NC4HW4 {1, 1 + 2K, H, W}: channel 0 the
// anchor flag, 1..K the indices (-1 unused), K+1..2K the weights 1/(dist + EPS) over their sum
// (summed nearest first; 0 unused), padding lanes 0.
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "lukss_key.glsl"
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int K = 8;  // at most Graph::kLukssMaxKnn
layout(constant_id = 2) const bool NON_ANCHOR_KNN = false;
layout(constant_id = 3) const float EPS = 1.0;

const int C4 = (1 + 2 * K + 3) / 4;

TENSOR_IN_F32(0, U);
layout(binding = 1) readonly buffer State { uint state[]; };
TENSOR_OUT_F32(2, y);

layout(push_constant) uniform Push {
  int H;
  int W;
  int groupsX;
} p;

uint bestD[K];
int bestI[K];
uint threshold;

// Offers pixel (y, x), known to be in the image, to the sorted list.
void offer(int y0, int x0, int y, int x) {
  const int q = y * p.W + x;
  if (!lukssIsAnchor(lukssKey(LOAD4_F32(U, q).x), threshold)) return;
  const uint dy = uint(abs(y - y0)), dx = uint(abs(x - x0));
  const uint d = dy * dy + dx * dx;
  if (d > bestD[K - 1] || (d == bestD[K - 1] && q >= bestI[K - 1])) return;
  bestD[K - 1] = d;
  bestI[K - 1] = q;
  [[unroll]] for (int j = K - 1; j > 0; --j) {
    if (bestD[j] < bestD[j - 1] || (bestD[j] == bestD[j - 1] && bestI[j] < bestI[j - 1])) {
      const uint td = bestD[j];
      bestD[j] = bestD[j - 1];
      bestD[j - 1] = td;
      const int ti = bestI[j];
      bestI[j] = bestI[j - 1];
      bestI[j - 1] = ti;
    }
  }
}

float channel(int c, bool anchor, float w[K]) {
  if (c == 0) return anchor ? 1.0 : 0.0;
  if (c <= K) return float(bestI[c - 1]);
  if (c <= 2 * K) return w[c - 1 - K];
  return 0.0;
}

void main() {
  const int i = FOLDED_INVOCATION;
  const int pixels = p.H * p.W;
  if (i >= pixels) return;
  threshold = state[0];
  const int y0 = i / p.W, x0 = i - y0 * p.W;
  const bool anchor = lukssIsAnchor(lukssKey(LOAD4_F32(U, i).x), threshold);
  [[unroll]] for (int j = 0; j < K; ++j) {
    bestD[j] = 0xFFFFFFFFu;
    bestI[j] = -1;
  }
  if (anchor || NON_ANCHOR_KNN) {
    const int maxR = max(max(y0, p.H - 1 - y0), max(x0, p.W - 1 - x0));
    for (int r = 1; r <= maxR; ++r) {
      if (bestI[K - 1] >= 0 && bestD[K - 1] < uint(r) * uint(r)) break;
      const int xa = max(x0 - r, 0), xb = min(x0 + r, p.W - 1);
      if (y0 - r >= 0)
        for (int x = xa; x <= xb; ++x) offer(y0, x0, y0 - r, x);
      if (y0 + r < p.H)
        for (int x = xa; x <= xb; ++x) offer(y0, x0, y0 + r, x);
      const int ya = max(y0 - r + 1, 0), yb = min(y0 + r - 1, p.H - 1);
      if (x0 - r >= 0)
        for (int y = ya; y <= yb; ++y) offer(y0, x0, y, x0 - r);
      if (x0 + r < p.W)
        for (int y = ya; y <= yb; ++y) offer(y0, x0, y, x0 + r);
    }
  }
  float w[K];
  precise float total = 0.0;
  [[unroll]] for (int j = 0; j < K; ++j) {
    w[j] = bestI[j] >= 0 ? 1.0 / (sqrt(float(bestD[j])) + EPS) : 0.0;
    total += w[j];
  }
  [[unroll]] for (int j = 0; j < K; ++j) w[j] = bestI[j] >= 0 ? w[j] / total : 0.0;
  [[unroll]] for (int c4 = 0; c4 < C4; ++c4)
    STORE4_F32(y, c4 * pixels + i, vec4(channel(4 * c4, anchor, w), channel(4 * c4 + 1, anchor, w),
                              channel(4 * c4 + 2, anchor, w), channel(4 * c4 + 3, anchor, w)));
}
