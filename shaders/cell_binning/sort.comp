#version 450
#extension GL_GOOGLE_include_directive : require
// Cell binning (engine/ops/cell_binning.h), pass 3 of 3: one invocation per cell sorts its segment of the
// list by entry id (insertion sort: segments are short), so a gather over the cell sums in a fixed order.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer Offsets { uint offsets[]; };
layout(std430, binding = 1) buffer List { uint list[]; };
layout(push_constant) uniform Push {
  uint cells;
} p;
void main() {
  const uint c = global_index();
  if (c >= p.cells) return;
  const uint begin = offsets[c], end = offsets[c + 1u];
  for (uint i = begin + 1u; i < end; ++i) {
    const uint key = list[i];
    uint j = i;
    while (j > begin && list[j - 1u] > key) {
      list[j] = list[j - 1u];
      --j;
    }
    list[j] = key;
  }
}
