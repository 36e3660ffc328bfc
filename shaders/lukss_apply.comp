#version 450
// LU-KSS's aligned disparity s * d_new + t per pixel, (s, t) from lukss_fit {1, 2, H, W}.
layout(local_size_x_id = 0) in;

layout(binding = 0) uniform samplerBuffer DNew;
layout(binding = 1) uniform samplerBuffer Fit;
layout(binding = 2) writeonly buffer Y { vec4 y[]; };

layout(push_constant) uniform Push {
  int pixels;
  int groupsX;
} p;

void main() {
  const int i = (int(gl_WorkGroupID.y) * p.groupsX + int(gl_WorkGroupID.x)) * int(gl_WorkGroupSize.x) +
                int(gl_LocalInvocationID.x);
  if (i >= p.pixels) return;
  const vec4 f = texelFetch(Fit, i);
  precise const float v = f.x * texelFetch(DNew, i).x + f.y;
  y[i] = vec4(v, 0.0, 0.0, 0.0);
}
