#version 450
#extension GL_GOOGLE_include_directive : require
// scatter_add_rows on rgba32f texels: scatter_add_rows_texel_body.glsl.
#define VEC vec4
#define OUT_FORMAT rgba32f
#define LOAD(img, i) imageLoad(img, i)
#include "scatter_add_rows_texel_body.glsl"
