#version 450
#extension GL_GOOGLE_include_directive : require
// Batch norm dx, one channel per invocation (any C): batch_dx.glsl.
#include "batch_dx.glsl"
