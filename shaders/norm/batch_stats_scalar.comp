#version 450
#extension GL_GOOGLE_include_directive : require
// Batch-norm chunk statistics, one channel per invocation (any C): batch_stats.glsl.
#include "batch_stats.glsl"
