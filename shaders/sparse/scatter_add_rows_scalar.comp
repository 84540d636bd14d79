#version 450
#extension GL_GOOGLE_include_directive : require
// scatter_add_rows on r32f texels: scatter_add_rows_texel_body.glsl.
#define VEC float
#define OUT_FORMAT r32f
#define LOAD(img, i) imageLoad(img, i).x
#include "scatter_add_rows_texel_body.glsl"
