#version 450
#extension GL_GOOGLE_include_directive : require
// Batch norm dx, four channels per invocation (C % 4 == 0, aligned views): batch_dx.glsl.
#define BN_VEC4 1
#include "batch_dx.glsl"
