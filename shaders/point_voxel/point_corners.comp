#version 450
#extension GL_GOOGLE_include_directive : require
// Per point: the coarse rows and renormalised trilinear weights of its 8 corners and the row of its cell.
// Corner k = ox + 2oy + 4oz at base + S · o, base = floor(p / S) · S (points are >= 0: inside the grid),
// weight Π (o ? f : 1 - f) with f = (p - base) / S, 0 if the corner is missing, then w /= Σ w + 1e-8.
// A point the gathers cannot find (outside the grid, shadowed in the index grid) gets no corners and no
// cell, so the forward and backward maps stay exact transposes.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform isamplerBuffer point_coords;   // rgba32i, (n_points, 4)
layout(binding = 1) uniform isamplerBuffer coarse_coords;  // rgba32i, (n_voxels, 4)
layout(binding = 2) uniform isamplerBuffer point_grid;   // r32i, (nz, ny, nx) at the point stride
layout(binding = 3) uniform isamplerBuffer coarse_grid;  // r32i, at the coarse stride
layout(binding = 4, r32i) uniform writeonly iimageBuffer corner_rows;  // (8, n_points)
layout(binding = 5, r32f) uniform writeonly imageBuffer corner_w;      // (8, n_points)
layout(binding = 6, r32i) uniform writeonly iimageBuffer cell_rows;    // (n_points)
layout(push_constant) uniform Push {
  uint n_points;
  int point_stride, coarse_stride;
  int pnx, pny, pnz;  // point level dims
  int cnx, cny, cnz;  // coarse level dims
} p;
#include "find_point.glsl"
// The coarse row at coarse-grid cell g >= 0 with batch b, or -1 (no division: g is in grid units).
int find_coarse(ivec3 g, int b) {
  if (any(greaterThanEqual(g, ivec3(p.cnx, p.cny, p.cnz)))) return -1;
  const int r = texelFetch(coarse_grid, (g.z * p.cny + g.y) * p.cnx + g.x).r;
  return r >= 0 && texelFetch(coarse_coords, r) == ivec4(g * p.coarse_stride, b) ? r : -1;
}
void main() {
  const uint i = global_index();
  if (i >= p.n_points) return;
  const uint n = p.n_points;
  const ivec4 c = texelFetch(point_coords, int(i));
  if (find_point(c, p.point_stride, ivec3(p.pnx, p.pny, p.pnz)) != int(i)) {
    for (uint k = 0; k < 8; ++k) {
      imageStore(corner_rows, int(k * n + i), ivec4(-1));
      imageStore(corner_w, int(k * n + i), vec4(0.0));
    }
    imageStore(cell_rows, int(i), ivec4(-1));
    return;
  }
  const int S = p.coarse_stride;
  const ivec3 cell = c.xyz / S;
  const vec3 f = vec3(c.xyz - cell * S) / float(S);
  int rows[8];
  float w[8];
  float sum = 0.0;
  for (int k = 0; k < 8; ++k) {
    const ivec3 o = ivec3(k & 1, (k >> 1) & 1, (k >> 2) & 1);
    rows[k] = find_coarse(cell + o, c.w);
    const vec3 a = mix(vec3(1.0) - f, f, bvec3(o));
    w[k] = rows[k] >= 0 ? a.x * a.y * a.z : 0.0;
    sum += w[k];
  }
  const float inv = 1.0 / (sum + 1e-8);
  for (int k = 0; k < 8; ++k) {
    imageStore(corner_rows, int(uint(k) * n + i), ivec4(rows[k]));
    imageStore(corner_w, int(uint(k) * n + i), vec4(w[k] * inv));
  }
  imageStore(cell_rows, int(i), ivec4(rows[0]));
}
