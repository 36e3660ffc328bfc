#version 450
// Fused multi-head attention over token matrices {B, C, 1, N} in NC4HW4 (texel (b * C4 + c4) * N
// + token): out[b, h * dh + j, n] = sum_m softmax_m(scale * q_n . k_m) v_m[j].
//
// Streamed, flash-attention style: keys are visited in blocks of KB, and each query keeps a
// running maximum, a running sum of exponentials and an unnormalised output, rescaled by
// exp(old max - new max) after every block (1 unless the maximum grew). No Nq x Nk matrix
// ever exists.
//
// Register blocking: each invocation owns TQ queries of one head, so each k and v texel it
// fetches serves TQ queries, and its TQ x DH4 query texels are read once, before the key loop
// (re-fetching them per key block measured 30% slower on lavapipe).
// Lanes along x own interleaved queries (query = block + t * LX + lane), so the 8 lanes of a
// lavapipe SIMD gather read neighbouring texels. Every loop bound that indexes a register array
// is a specialization constant and unrolled, so the arrays stay in registers (a rolled head-dim
// loop indexes them dynamically, which lavapipe makes 5-7x slower).
// Each output is summed in key order inside one invocation: reproducible, no atomics.
//
// USE_SHARED (GPUs): the workgroup stages KT keys and values at a time in shared memory, each
// texel fetched once for all its queries instead of once per invocation. The blocks of KB keys
// and their arithmetic are the same, so the bits are too.
#extension GL_EXT_control_flow_attributes : require
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
#include "dispatch_index.glsl"

layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int TQ = 16;  // queries per invocation
layout(constant_id = 2) const int KB = 4;   // keys per block
layout(constant_id = 3) const int DH4 = 16;  // head dim / 4
layout(constant_id = 4) const bool USE_SHARED = false;
layout(constant_id = 5) const int KT = 32;  // keys per shared tile, a multiple of KB

TENSOR_IN(0, Q);
TENSOR_IN(1, K);
TENSOR_IN(2, V);
TENSOR_OUT(3, outData);

layout(push_constant) uniform Push {
  int nq, nk;
  int heads;
  int qC4, kC4, vC4;  // channel texels (C4) of each tensor
  int q4, k4, v4;     // channel offsets / 4
  int outC4;          // dim / 4
  float scale;
  // This dispatch's query blocks [blockBase, blockEnd) of ceil(nq / (LX * TQ)) per (batch, head):
  // a long layer runs as several dispatches.
  int blockBase, blockEnd;
  int groupsX;        // the block index is folded into x and y when it exceeds the x limit
} p;

const int LX = int(gl_WorkGroupSize.x);
// Below any real score, yet finite: exp(kLowest - max) is 0 without producing inf - inf.
const float kLowest = -3.0e38;
// Texel i * KT + key of a tile: the fill's neighbouring invocations read neighbouring keys and
// write neighbouring entries; in the key loop every invocation reads the same entry (broadcast).
// Sized 1 when unused, so devices with little shared memory still accept the kernel.
shared vec4 sK[USE_SHARED ? KT * DH4 : 1];
shared vec4 sV[USE_SHARED ? KT * DH4 : 1];

void main() {
  const int block = p.blockBase + FOLDED_GROUP;
  if (block >= p.blockEnd) return;
  const int b = int(gl_WorkGroupID.z) / p.heads;
  const int h = int(gl_WorkGroupID.z) - b * p.heads;
  const int first = block * LX * TQ + int(gl_LocalInvocationID.x);

  int query[TQ];
  [[unroll]] for (int t = 0; t < TQ; ++t) query[t] = min(first + t * LX, p.nq - 1);

  const int qBase = (b * p.qC4 + p.q4 + h * DH4) * p.nq;
  vec4 q[TQ][DH4];
  [[unroll]] for (int i = 0; i < DH4; ++i)
    [[unroll]] for (int t = 0; t < TQ; ++t) q[t][i] = LOAD4(Q, qBase + i * p.nq + query[t]);

  vec4 acc[TQ][DH4];
  float runMax[TQ], runSum[TQ];
  [[unroll]] for (int t = 0; t < TQ; ++t) {
    runMax[t] = kLowest;
    runSum[t] = 0.0;
    [[unroll]] for (int i = 0; i < DH4; ++i) acc[t][i] = vec4(0.0);
  }

  const int kBase = (b * p.kC4 + p.k4 + h * DH4) * p.nk;
  const int vBase = (b * p.vC4 + p.v4 + h * DH4) * p.nk;
  const int tileKeys = USE_SHARED ? KT : p.nk;
  for (int t0 = 0; t0 < p.nk; t0 += tileKeys) {
    if (USE_SHARED) {
      barrier();  // the last tile's readers are done
      for (int e = int(gl_LocalInvocationID.x); e < KT * DH4; e += LX) {
        const int i = e / KT;
        const int key = min(t0 + e - i * KT, p.nk - 1);
        sK[e] = LOAD4(K, kBase + i * p.nk + key);
        sV[e] = LOAD4(V, vBase + i * p.nk + key);
      }
      barrier();
    }
    const int tileEnd = min(t0 + tileKeys, p.nk);
    for (int m0 = t0; m0 < tileEnd; m0 += KB) {
      int key[KB];
      [[unroll]] for (int j = 0; j < KB; ++j) key[j] = min(m0 + j, p.nk - 1);

      float s[TQ][KB];
      [[unroll]] for (int t = 0; t < TQ; ++t)
        [[unroll]] for (int j = 0; j < KB; ++j) s[t][j] = 0.0;
      [[unroll]] for (int i = 0; i < DH4; ++i) {
        vec4 kv[KB];
        [[unroll]] for (int j = 0; j < KB; ++j)
          kv[j] = USE_SHARED ? sK[i * KT + key[j] - t0] : LOAD4(K, kBase + i * p.nk + key[j]);
        [[unroll]] for (int t = 0; t < TQ; ++t)
          [[unroll]] for (int j = 0; j < KB; ++j) s[t][j] += dot(q[t][i], kv[j]);
      }

      // Online softmax: keys past the end (the last block's clamped copies) get weight 0.
      float rescale[TQ];
      [[unroll]] for (int t = 0; t < TQ; ++t) {
        float blockMax = kLowest;
        [[unroll]] for (int j = 0; j < KB; ++j) {
          s[t][j] = m0 + j < p.nk ? s[t][j] * p.scale : kLowest;
          blockMax = max(blockMax, s[t][j]);
        }
        const float newMax = max(runMax[t], blockMax);
        rescale[t] = exp(runMax[t] - newMax);
        float sum = 0.0;
        [[unroll]] for (int j = 0; j < KB; ++j) {
          s[t][j] = exp(s[t][j] - newMax);
          sum += s[t][j];
        }
        runSum[t] = runSum[t] * rescale[t] + sum;
        runMax[t] = newMax;
      }

      [[unroll]] for (int i = 0; i < DH4; ++i) {
        vec4 vv[KB];
        [[unroll]] for (int j = 0; j < KB; ++j)
          vv[j] = USE_SHARED ? sV[i * KT + key[j] - t0] : LOAD4(V, vBase + i * p.nk + key[j]);
        [[unroll]] for (int t = 0; t < TQ; ++t) {
          vec4 a = acc[t][i] * rescale[t];
          [[unroll]] for (int j = 0; j < KB; ++j) a += s[t][j] * vv[j];
          acc[t][i] = a;
        }
      }
    }
  }

  const int outBase = (b * p.outC4 + h * DH4) * p.nq;
  [[unroll]] for (int t = 0; t < TQ; ++t) {
    const int n = first + t * LX;
    if (n >= p.nq) continue;
    [[unroll]] for (int i = 0; i < DH4; ++i) STORE4(outData, outBase + i * p.nq + n, acc[t][i] / runSum[t]);
  }
}
