#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Layer norm backward dx on rgba32f texels, C % 4 == 0: backward_dx_body.glsl.
#define W 4
#define VEC vec4
#define COMP(v, j) v[j]
#define OUT_FORMAT rgba32f
#define FETCH(t, i) texelFetch(t, i)
#define LOAD(img, i) imageLoad(img, i)
#include "backward_dx_body.glsl"
