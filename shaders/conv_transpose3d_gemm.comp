#version 450
// ConvTranspose3d as stride-cubed implicit GEMMs in fp32: shaders/include/conv_transpose3d_gemm.glsl.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "conv_transpose3d_gemm.glsl"
