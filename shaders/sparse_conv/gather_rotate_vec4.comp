#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#extension GL_KHR_shader_subgroup_vote : require
// Sparse convolution, CPU formulation, features as rgba32f texels (Cin % 4 == 0): gather_rotate.glsl.
#define FEATURES_VEC4 1
#define FEATURES_VEC2 0
#include "gather_rotate.glsl"
