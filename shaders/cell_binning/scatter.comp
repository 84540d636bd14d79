#version 450
#extension GL_GOOGLE_include_directive : require
// Cell binning (engine/ops/cell_binning.h), pass 2 of 3: each binned entry takes a slot in its cell's
// segment of the list (cursor: the zeroed cell counts, incremented atomically). The order within a segment
// depends on scheduling; pass 3 (sort.comp) restores a fixed order.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(std430, binding = 0) readonly buffer EntryCell { int entry_cell[]; };
layout(std430, binding = 1) readonly buffer Offsets { uint offsets[]; };
layout(std430, binding = 2) buffer Cursor { uint cursor[]; };
layout(std430, binding = 3) writeonly buffer List { uint list[]; };
layout(push_constant) uniform Push {
  uint entries;
} p;
void main() {
  const uint e = global_index();
  if (e >= p.entries) return;
  const int cell = entry_cell[e];
  if (cell < 0) return;
  list[offsets[cell] + atomicAdd(cursor[cell], 1u)] = e;
}
