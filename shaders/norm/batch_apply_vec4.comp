#version 450
#extension GL_GOOGLE_include_directive : require
// Batch norm apply, four channels per invocation (C % 4 == 0, aligned views): batch_apply.glsl.
#define BN_VEC4 1
#include "batch_apply.glsl"
