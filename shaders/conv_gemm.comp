#version 450
// Convolution (groups = 1) and linear layers as an implicit GEMM in fp32: shaders/include/conv_gemm.glsl.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "conv_gemm.glsl"
