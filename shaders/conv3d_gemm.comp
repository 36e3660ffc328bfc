#version 450
// Conv3d over NC4DHW4 volumes as an implicit GEMM in fp32: shaders/include/conv3d_gemm.glsl.
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#include "conv3d_gemm.glsl"
