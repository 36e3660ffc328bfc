// Reading LU-KSS's anchor graph {1, 1 + 2K, H, W} (NC4HW4) for one pixel: the including shader
// declares K and the graph as TENSOR_IN Graph (tensor_io.glsl).
#ifndef COGSTEREO_LUKSS_GRAPH_GLSL
#define COGSTEREO_LUKSS_GRAPH_GLSL

const int GRAPH_C4 = (1 + 2 * K + 3) / 4;

float graphChannel(vec4 g[GRAPH_C4], int c) { return g[c / 4][c % 4]; }

void readGraph(int pixel, int pixels, out vec4 g[GRAPH_C4]) {
  [[unroll]] for (int c4 = 0; c4 < GRAPH_C4; ++c4) g[c4] = LOAD4_F32(Graph, c4 * pixels + pixel);
}

#endif
