#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Back-projection forward: one invocation per (voxel, group of QG quads of 4 channels), so the projection
// into each view is shared by QG quads. Over the views where the voxel
// centre projects inside the validity box with z > 0 (project.glsl), the mean and the standard deviation
// sqrt(max(E[f²] - E[f]², 0) + eps) of the bilinear samples, computed with Welford's update (equal to
// E[f²] - E[f]² in exact arithmetic, without its cancellation in float). Voxels seen by no view get
// mean = std = 0. The quad-0 invocation also writes the valid-view count and the mean depth over the
// valid views (0 when none), which depth_stats / depth_normalise turn into the depth channel.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool FEATURES_VEC4 = false;
layout(constant_id = 2) const uint QG = 1;  // quads per invocation
layout(binding = 0) uniform samplerBuffer features;
layout(binding = 1) uniform samplerBuffer cameras;
layout(binding = 2) uniform isamplerBuffer coords;  // rgba32i, (N, 4)
layout(std430, binding = 3) writeonly buffer Mean { float mean_out[]; };
layout(std430, binding = 4) writeonly buffer Std { float std_out[]; };
layout(std430, binding = 5) writeonly buffer Count { int count_out[]; };
layout(std430, binding = 6) writeonly buffer Depth { float depth_raw[]; };
layout(push_constant) uniform Push {
  uint voxels;
  uint views, height, width, channels, quads;
  float eps;
  uint groups;  // ceil(quads / QG)
  float box_u_lo, box_v_lo, box_u_hi, box_v_hi;  // the validity box (project.glsl)
} p;
#include "project.glsl"
#include "sample.glsl"

void main() {
  const uint i = global_index();
  if (i >= p.voxels * p.groups) return;
  const uint n = i / p.groups, q0 = (i - n * p.groups) * QG;
  const ivec3 c = texelFetch(coords, int(n)).xyz;
  uint count = 0u;
  float zsum = 0.0;
  vec4 mean[QG], m2[QG];
  [[unroll]] for (uint g = 0u; g < QG; ++g) {
    mean[g] = vec4(0.0);
    m2[g] = vec4(0.0);
  }
  for (uint v = 0u; v < p.views; ++v) {
    ivec2 corner;
    vec2 frac;
    float z;
    if (!project_voxel(c, v, corner, frac, z)) continue;
    ++count;
    zsum += z;
    const float inv = 1.0 / float(count);
    [[unroll]] for (uint g = 0u; g < QG; ++g) {
      if (q0 + g >= p.quads) continue;
      const vec4 s = sample_quad(v, corner, frac, q0 + g);
      const vec4 delta = s - mean[g];
      mean[g] += delta * inv;
      m2[g] += delta * (s - mean[g]);
    }
  }
  [[unroll]] for (uint g = 0u; g < QG; ++g) {
    const uint q = q0 + g;
    if (q >= p.quads) continue;
    const vec4 sd = count == 0u ? vec4(0.0) : sqrt(max(m2[g] / float(max(count, 1u)), vec4(0.0)) + p.eps);
    [[unroll]] for (uint k = 0u; k < 4u; ++k) {
      const uint ch = 4u * q + k;
      if (ch >= p.channels) continue;
      mean_out[n * p.channels + ch] = mean[g][k];
      std_out[n * p.channels + ch] = sd[k];
    }
  }
  if (q0 == 0u) {
    count_out[n] = int(count);
    depth_raw[n] = count == 0u ? 0.0 : zsum / float(count);
  }
}
