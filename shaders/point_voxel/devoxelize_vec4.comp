#version 450
#extension GL_GOOGLE_include_directive : require
// devoxelize with rgba32f output texels, for C % 4 == 0 (inputs rgba32f too: kVec4).
#define VEC4_OUT
#define OUT_FORMAT rgba32f
#include "devoxelize_body.glsl"
