// The entries of coarse voxel j's list, visited in a fixed order: for k = 0..7, the positions of the cell
// c_j - S · o_k (x fastest); an entry is a point q there whose corner k is j with a non-zero weight (corner
// 0 always weighs > 0, so voxel j's first entries are exactly the points of its cell). The corner check
// also rejects points of another batch, so the grid needs no coordinate compare here. Needs `point_grid`
// (r32i, (nz, ny, nx)), `corner_rows` (r32i), `corner_w` (r32f, (8, n_points)) and the push fields used below.
bool voxel_entry(uint j, uint k, ivec3 pos, out int q, out float w) {
  q = -1;
  w = 0.0;
  if (any(lessThan(pos, ivec3(0)))) return false;
  const ivec3 g = pos / p.point_stride;
  if (any(greaterThanEqual(g, ivec3(p.pnx, p.pny, p.pnz)))) return false;
  q = texelFetch(point_grid, (g.z * p.pny + g.y) * p.pnx + g.x).r;
  if (q < 0) return false;
  const int e = int(k * p.n_points + uint(q));
  w = texelFetch(corner_w, e).r;
  return texelFetch(corner_rows, e).r == int(j) && (k == 0u || w != 0.0);
}
#define FOR_VOXEL_ENTRIES(j, cj)                                                    \
  for (uint k = 0u; k < 8u; ++k) {                                                  \
    const ivec3 base_ = cj - p.ratio * p.point_stride *                             \
                                 ivec3(k & 1u, (k >> 1) & 1u, (k >> 2) & 1u);       \
    for (int t = 0; t < p.ratio * p.ratio * p.ratio; ++t) {                         \
      const ivec3 u_ = ivec3(t % p.ratio, (t / p.ratio) % p.ratio, t / (p.ratio * p.ratio)); \
      int q;                                                                        \
      float w;                                                                      \
      if (voxel_entry(j, k, base_ + p.point_stride * u_, q, w))
#define END_FOR_VOXEL_ENTRIES \
  }                           \
  }
