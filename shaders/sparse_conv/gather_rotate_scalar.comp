#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
#extension GL_KHR_shader_subgroup_basic : require
#extension GL_KHR_shader_subgroup_shuffle : require
#extension GL_KHR_shader_subgroup_vote : require
// Sparse convolution, CPU formulation, features as r32f texels (any Cin): gather_rotate.glsl.
#define FEATURES_VEC4 0
#define FEATURES_VEC2 0
#include "gather_rotate.glsl"
