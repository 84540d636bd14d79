#version 450
#extension GL_GOOGLE_include_directive : require
// gather_rows reading rgba32f texels: gather_rows_texel_body.glsl.
#define OUT_FORMAT rgba32f
#define STORE(i, v) imageStore(dst, i, v)
#include "gather_rows_texel_body.glsl"
