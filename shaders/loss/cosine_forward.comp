#version 450
#extension GL_GOOGLE_include_directive : require
// Cosine distance of row vectors, pass 1: workgroup w sums, over its chunk of rows r, d_r = 1 − |c_r|
// (absolute, spec constant 1 = 1) or 1 − c_r, c_r = x_r·t_r / (max(|x_r|, eps) · max(|t_r|, eps)), into
// partial[2w] (loss/finish adds the partials in order and divides by the row count).
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint ABSOLUTE = 1u;
#include "workgroup_sum.glsl"
layout(std430, binding = 0) readonly buffer X { float x[]; };
layout(std430, binding = 1) readonly buffer T { float t[]; };
layout(std430, binding = 2) writeonly buffer Partial { float partial[]; };
layout(push_constant) uniform Push { uint rows; uint cols; uint chunk; float eps; } p;
void main() {
  const uint begin = gl_WorkGroupID.x * p.chunk, end = min(begin + p.chunk, p.rows);
  float s = 0.0;
  for (uint r = begin + gl_LocalInvocationID.x; r < end; r += gl_WorkGroupSize.x) {
    float xt = 0.0, xx = 0.0, tt = 0.0;
    for (uint c = 0u; c < p.cols; ++c) {
      const float a = x[r * p.cols + c], b = t[r * p.cols + c];
      xt += a * b;
      xx += a * a;
      tt += b * b;
    }
    const float cosine = xt / (max(sqrt(xx), p.eps) * max(sqrt(tt), p.eps));
    s += 1.0 - (ABSOLUTE != 0u ? abs(cosine) : cosine);
  }
  const float total = workgroup_sum(vec4(s, 0, 0, 0)).x;
  if (gl_LocalInvocationID.x == 0u) {
    partial[2u * gl_WorkGroupID.x] = total;
    partial[2u * gl_WorkGroupID.x + 1u] = 0.0;
  }
}
