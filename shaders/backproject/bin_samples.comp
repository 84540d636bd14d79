#version 450
#extension GL_GOOGLE_include_directive : require
// Backward, pass 1 of 6: one invocation per (voxel n, view v), entry e = n·V + v. A valid sample is
// binned under its top-left texel ("cell" (v·H + y0)·W + x0): the entry's cell and fractions are stored
// and the cell's count incremented (an integer atomic: the counts are the same in any order).
// Passes 2-4 are ops::cell_binning's (engine/ops/cell_binning.h).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer cameras;
layout(binding = 1) uniform isamplerBuffer coords;
layout(std430, binding = 2) writeonly buffer EntryCell { int entry_cell[]; };
layout(std430, binding = 3) writeonly buffer EntryFrac { vec2 entry_frac[]; };
layout(std430, binding = 4) buffer CellCount { uint cell_count[]; };
layout(push_constant) uniform Push {
  uint voxels;
  uint views, height, width, channels, quads;
  float box_u_lo, box_v_lo, box_u_hi, box_v_hi;  // the validity box (project.glsl)
} p;
#include "project.glsl"

void main() {
  const uint e = global_index();
  if (e >= p.voxels * p.views) return;
  const uint n = e / p.views, v = e - n * p.views;
  ivec2 corner;
  vec2 frac;
  float z;
  if (!project_voxel(texelFetch(coords, int(n)).xyz, v, corner, frac, z)) {
    entry_cell[e] = -1;
    return;
  }
  const uint cell = (v * p.height + uint(corner.y)) * p.width + uint(corner.x);
  entry_cell[e] = int(cell);
  entry_frac[e] = frac;
  atomicAdd(cell_count[cell], 1u);
}
