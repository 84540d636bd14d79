#version 450
#extension GL_GOOGLE_include_directive : require
// Batch norm apply, one channel per invocation (any C): batch_apply.glsl.
#include "batch_apply.glsl"
