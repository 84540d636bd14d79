#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Fused group-norm apply (+ residual, + ReLU) on r32f texels, any C: apply_fused_body.glsl.
#define W 1
#define VEC float
#define COMP(v, j) v
#define OUT_FORMAT r32f
#define FETCH(t, i) texelFetch(t, i).x
#include "apply_fused_body.glsl"
