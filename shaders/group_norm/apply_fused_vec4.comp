#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Fused group-norm apply (+ residual, + ReLU) on rgba32f texels, C % 4 == 0: apply_fused_body.glsl.
#define W 4
#define VEC vec4
#define COMP(v, j) v[j]
#define OUT_FORMAT rgba32f
#define FETCH(t, i) texelFetch(t, i)
#include "apply_fused_body.glsl"
