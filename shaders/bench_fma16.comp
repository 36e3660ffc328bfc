// requires: GL_EXT_shader_explicit_arithmetic_types_float16
#version 450
// cogstereo bench peaks: fp16 multiply-add throughput, bench_fma.comp's rounds on f16vec4
// registers (64 flops a round). The sum is stored as fp32 so that the output binding is the one
// every tensor uses. Only dispatched where the device enables shaderFloat16.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require
#include "tensor_io.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int ITERATIONS = 1024;

TENSOR_OUT(0, outData);

layout(push_constant) uniform Push {
  float seed;  // 0 at run time: not a constant the compiler could fold the loop with
}
p;

void main() {
  const float16_t base = float16_t(p.seed + float(gl_GlobalInvocationID.x % 64u) * 1e-3);
  f16vec4 a0 = f16vec4(base), a1 = a0 + float16_t(0.1), a2 = a0 + float16_t(0.2), a3 = a0 + float16_t(0.3);
  f16vec4 a4 = a0 + float16_t(0.4), a5 = a0 + float16_t(0.5), a6 = a0 + float16_t(0.6), a7 = a0 + float16_t(0.7);
  const f16vec4 m = f16vec4(0.875), c = f16vec4(0.125);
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
  STORE4(outData, int(gl_GlobalInvocationID.x), vec4(((a0 + a1) + (a2 + a3)) + ((a4 + a5) + (a6 + a7))));
}
