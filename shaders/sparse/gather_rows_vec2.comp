#version 450
#extension GL_GOOGLE_include_directive : require
// gather_rows reading rg32f texels: gather_rows_texel_body.glsl.
#define OUT_FORMAT r32f
#define STORE(i, v) { imageStore(dst, 2 * (i), (v).xxxx); imageStore(dst, 2 * (i) + 1, (v).yyyy); }
#include "gather_rows_texel_body.glsl"
