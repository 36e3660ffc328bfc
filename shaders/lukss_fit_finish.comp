#version 450
// LU-KSS's fit output {1, 2, H, W}, one invocation per pixel: an anchor keeps its own (s, t)
// from lukss_fit_anchor; a non-anchor takes the global mean (lukss_mean_total), or with
// NON_ANCHOR_KNN the mean of its listed anchors' (s, t) in slot order ((1, 0) if none).
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int K = 8;
layout(constant_id = 2) const bool NON_ANCHOR_KNN = false;

TENSOR_IN_F32(0, AnchorFit);
TENSOR_IN_F32(1, Mean);  // unused with NON_ANCHOR_KNN
TENSOR_IN_F32(2, Graph);
TENSOR_OUT_F32(3, y);

#include "lukss_graph.glsl"

layout(push_constant) uniform Push {
  int pixels;
  int groupsX;
} p;

void main() {
  const int i = FOLDED_INVOCATION;
  if (i >= p.pixels) return;
  const vec4 own = LOAD4_F32(AnchorFit, i);
  if (own.z != 0.0) {
    STORE4_F32(y, i, vec4(own.xy, 0.0, 0.0));
    return;
  }
  if (!NON_ANCHOR_KNN) {
    STORE4_F32(y, i, vec4(LOAD4_F32(Mean, 0).xy, 0.0, 0.0));
    return;
  }
  vec4 g[GRAPH_C4];
  readGraph(i, p.pixels, g);
  precise float s = 0.0, t = 0.0;
  float count = 0.0;
  [[unroll]] for (int j = 0; j < K; ++j) {
    const int q = int(graphChannel(g, 1 + j));
    if (q >= 0) {
      const vec4 f = LOAD4_F32(AnchorFit, q);
      s += f.x;
      t += f.y;
      count += 1.0;
    }
  }
  STORE4_F32(y, i, count > 0.0 ? vec4(s / count, t / count, 0.0, 0.0) : vec4(1.0, 0.0, 0.0, 0.0));
}
