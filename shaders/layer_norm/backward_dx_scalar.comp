#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Layer norm backward dx on r32f texels, any C: backward_dx_body.glsl.
#define W 1
#define VEC float
#define COMP(v, j) v
#define OUT_FORMAT r32f
#define FETCH(t, i) texelFetch(t, i).x
#define LOAD(img, i) imageLoad(img, i).x
#include "backward_dx_body.glsl"
