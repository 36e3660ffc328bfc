// Activations shared by every kernel that fuses one. Codes match cogstereo::Activation.
#ifndef COGSTEREO_ACTIVATION_GLSL
#define COGSTEREO_ACTIVATION_GLSL

const int ACT_NONE = 0;
const int ACT_RELU = 1;
const int ACT_RELU6 = 2;
const int ACT_LEAKY_RELU = 3;
const int ACT_SIGMOID = 4;
const int ACT_TANH = 5;
const int ACT_GELU = 6;

// erfc(z) for z >= 0 with fractional error below 1.2e-7 (the Chebyshev fit in Numerical
// Recipes, 6.2). GLSL has no erf; computing erfc directly keeps relative accuracy in the tail,
// where GELU(x) for negative x is tiny.
vec4 erfcNonNegative(vec4 z) {
  vec4 t = 1.0 / (1.0 + 0.5 * z);
  vec4 poly = -1.26551223 + t * (1.00002368 + t * (0.37409196 + t * (0.09678418 + t * (-0.18628806 +
              t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277))))))));
  return t * exp(-z * z + poly);
}

// Exact-erf GELU: 0.5 x (1 + erf(x / sqrt 2)) = 0.5 x erfc(-x / sqrt 2).
vec4 geluErf(vec4 x) {
  vec4 u = x * 0.70710678118654752;
  vec4 e = erfcNonNegative(abs(u));
  vec4 erfcMinusU = mix(e, 2.0 - e, greaterThanEqual(u, vec4(0.0)));
  return 0.5 * x * erfcMinusU;
}

// The piecewise-linear activations, cheap enough to choose at run time: the GEMM kernels take
// them as a push constant, one pipeline for all four (runtime/ops/fused_activation.hpp).
vec4 activateLinear(vec4 v, int act, float alpha) {
  if (act == ACT_RELU) return max(v, vec4(0.0));
  if (act == ACT_RELU6) return clamp(v, vec4(0.0), vec4(6.0));
  if (act == ACT_LEAKY_RELU) return mix(v, v * alpha, lessThan(v, vec4(0.0)));
  return v;
}

vec4 activate(vec4 v, int act, float alpha) {
  if (act <= ACT_LEAKY_RELU) return activateLinear(v, act, alpha);
  if (act == ACT_SIGMOID) return 1.0 / (1.0 + exp(-v));
  // Clamped: some drivers evaluate tanh as a ratio of exponentials that overflows to NaN;
  // tanh(9) is 1 in fp32 already.
  if (act == ACT_TANH) return tanh(clamp(v, vec4(-9.0), vec4(9.0)));
  if (act == ACT_GELU) return geluErf(v);
  return v;
}

// act: ACT_NONE with the piecewise-linear code in linearAct (the GEMM kernels' push constant),
// or any code, a specialization constant, with linearAct unused.
vec4 activate(vec4 v, int act, int linearAct, float alpha) {
  return act == ACT_NONE ? activateLinear(v, linearAct, alpha) : activate(v, act, alpha);
}

#endif
