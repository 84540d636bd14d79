// 8-lane groups: the fused attention kernels run one group of 8 consecutive subgroup lanes per work item
// and pass values around the group by constant rotations (subgroupShuffle within the aligned 8 lanes; any
// subgroup size that is a multiple of 8). Needs GL_KHR_shader_subgroup_basic and _shuffle.
#ifndef UNIPLANE_ATTENTION_GROUPS_GLSL
#define UNIPLANE_ATTENTION_GROUPS_GLSL
// Invocations whose masked score is this get weight exp(NEG_MASKED - m) = 0 against any running max m,
// which starts at M_START (finite, so no inf - inf arises even where every key so far was masked).
const float NEG_MASKED = -2.0e30;
const float M_START = -1.0e30;

uint group_lane() { return gl_SubgroupInvocationID & 7u; }
// The group's index over the whole dispatch (the same for its 8 lanes).
uint group_index() {
  const uint first = gl_GlobalInvocationID.x - gl_LocalInvocationID.x;  // the workgroup's first invocation
  return (first + gl_SubgroupID * gl_SubgroupSize + gl_SubgroupInvocationID) >> 3u;
}
// The subgroup lane holding the value of group lane (lane + r) & 7.
uint rotated(uint r) {
  return (gl_SubgroupInvocationID & ~7u) | ((gl_SubgroupInvocationID + r) & 7u);
}
#endif
