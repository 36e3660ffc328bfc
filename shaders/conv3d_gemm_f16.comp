// requires: GL_EXT_shader_explicit_arithmetic_types_float16
#version 450
// conv3d_gemm.comp with fp16 arithmetic (shaders/include/conv3d_gemm.glsl): products and sums in
// f16vec4 registers, half the registers and shared memory of the fp32 kernel and, on GPUs with
// packed fp16 ALUs, twice the multiply-add rate; the bias and activation in fp32. Planned
// under Precision::FP16 where the device enables shaderFloat16 (CompileOptions::fp16Arithmetic).
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_EXT_shader_explicit_arithmetic_types_float16 : require
#define TENSOR_ARITH_FP16
#include "conv3d_gemm.glsl"
