#version 450
#extension GL_GOOGLE_include_directive : require
// Scalar r32f stores (any C); devoxelize_backward_vec4 stores rgba32f texels (C % 4 == 0).
#define OUT_FORMAT r32f
#include "devoxelize_backward_body.glsl"
