// The entries of coarse voxel j's list, visited in a fixed order: for k = 0..7, the positions of the cell
// c_j - S · o_k (x fastest); an entry is a point q there whose corner k is j with a non-zero weight (corner
// 0 always weighs > 0, so voxel j's first entries are exactly the points of its cell). The corner check
// also rejects points of another batch, so the grid needs no coordinate compare here. Positions are walked
// in point-grid units with counters, no integer division per probe (it is scalarised on CPU devices).
// Needs `point_grid` (r32i, (nz, ny, nx)), `corner_rows` (r32i), `corner_w` (r32f, (8, n_points)) and the
// push fields used below.
bool voxel_entry(uint j, uint k, ivec3 g, out int q, out float w) {
  q = -1;
  w = 0.0;
  if (any(lessThan(g, ivec3(0))) || any(greaterThanEqual(g, ivec3(p.pnx, p.pny, p.pnz)))) return false;
  q = texelFetch(point_grid, (g.z * p.pny + g.y) * p.pnx + g.x).r;
  if (q < 0) return false;
  const int e = int(k * p.n_points + uint(q));
  w = texelFetch(corner_w, e).r;
  return texelFetch(corner_rows, e).r == int(j) && (k == 0u || w != 0.0);
}
// Runs the statement after it for each entry (q, w) of voxel j at coordinate cj (a multiple of S).
#define FOR_VOXEL_ENTRIES(j, cj)                                                         \
  const ivec3 gj_ = (cj) / p.point_stride;                                               \
  const int cells_ = p.ratio * p.ratio * p.ratio;                                        \
  for (uint k = 0u; k < 8u; ++k) {                                                       \
    const ivec3 base_ = gj_ - p.ratio * ivec3(k & 1u, (k >> 1) & 1u, (k >> 2) & 1u);     \
    ivec3 u_ = ivec3(0);                                                                 \
    for (int t_ = 0; t_ < cells_; ++t_) {                                                \
      int q;                                                                             \
      float w;                                                                           \
      const bool hit_ = voxel_entry(j, k, base_ + u_, q, w);                             \
      if (++u_.x == p.ratio) {                                                           \
        u_.x = 0;                                                                        \
        if (++u_.y == p.ratio) {                                                         \
          u_.y = 0;                                                                      \
          ++u_.z;                                                                        \
        }                                                                                \
      }                                                                                  \
      if (hit_)
#define END_FOR_VOXEL_ENTRIES \
  }                           \
  }
