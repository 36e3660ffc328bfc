#version 450
// cogstereo bench peaks: fp32 multiply-add throughput. Every invocation runs ITERATIONS rounds
// of 8 independent vec4 fma chains on registers (independent, so the FMA latency is hidden),
// 64 flops a round, and stores their sum so that the compiler keeps the work. Vulkan lets fma()
// round twice; lavapipe and SwiftShader do, so there the figure is of multiply-add pairs.
#extension GL_GOOGLE_include_directive : require
#include "tensor_io.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int ITERATIONS = 1024;

TENSOR_OUT(0, outData);

layout(push_constant) uniform Push {
  float seed;  // 0 at run time: not a constant the compiler could fold the loop with
}
p;

void main() {
  const float base = p.seed + float(gl_GlobalInvocationID.x) * 1e-7;
  vec4 a0 = vec4(base), a1 = a0 + 0.1, a2 = a0 + 0.2, a3 = a0 + 0.3;
  vec4 a4 = a0 + 0.4, a5 = a0 + 0.5, a6 = a0 + 0.6, a7 = a0 + 0.7;
  const vec4 m = vec4(0.999), c = vec4(0.001);
  for (int k = 0; k < ITERATIONS; ++k) {
    a0 = fma(a0, m, c);
    a1 = fma(a1, m, c);
    a2 = fma(a2, m, c);
    a3 = fma(a3, m, c);
    a4 = fma(a4, m, c);
    a5 = fma(a5, m, c);
    a6 = fma(a6, m, c);
    a7 = fma(a7, m, c);
  }
  STORE4(outData, int(gl_GlobalInvocationID.x), ((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7)));
}
