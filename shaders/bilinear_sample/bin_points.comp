#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Backward to the image, pass 1 of 6: one invocation per sample e = n·P + p. A sample that can contribute
// is binned under its corner ("cell" (n·(H+1) + y0+1)·(W+1) + x0+1; corners start at -1 under zeros
// padding): the entry's cell and fractions are stored and the cell's count incremented (an integer
// atomic: the counts are the same in any order). Passes 2-4 are ops::cell_binning's
// (engine/ops/cell_binning.h).
#include "index.glsl"
layout(local_size_x_id = 0) in;
const bool FEATURES_VEC4 = false;  // taps.glsl's channel reads are unused here
layout(binding = 0) uniform samplerBuffer points;  // rg32f, (N, P)
layout(std430, binding = 1) writeonly buffer EntryCell { int entry_cell[]; };
layout(std430, binding = 2) writeonly buffer EntryFrac { vec2 entry_frac[]; };
layout(std430, binding = 3) buffer CellCount { uint cell_count[]; };
layout(push_constant) uniform Push {
  uint samples;
  uint points, height, width, channels, quads, border;
  uint groups;  // unused here
} p;
#include "taps.glsl"

void main() {
  const uint e = global_index();
  if (e >= p.samples) return;
  const uint n = e / p.points;
  ivec2 c;
  vec2 f;
  if (!point_taps(texelFetch(points, int(e)).xy, c, f)) {
    entry_cell[e] = -1;
    return;
  }
  const uint cell = (n * (p.height + 1u) + uint(c.y + 1)) * (p.width + 1u) + uint(c.x + 1);
  entry_cell[e] = int(cell);
  entry_frac[e] = f;
  atomicAdd(cell_count[cell], 1u);
}
