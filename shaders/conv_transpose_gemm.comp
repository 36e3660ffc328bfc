#version 450
// ConvTranspose2d as stride-squared implicit GEMMs in fp32: shaders/include/conv_transpose_gemm.glsl.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "conv_transpose_gemm.glsl"
