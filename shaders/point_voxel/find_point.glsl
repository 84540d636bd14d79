// The row of the point at coordinate q (a multiple of the point stride) in the points' dense index grid,
// or -1; the found row's coordinate (batch index included) is compared in full. Needs `point_coords`
// (rgba32i) and `point_grid` (r32i, (nz, ny, nx)) declared by the including shader.
int find_point(ivec4 q, int stride, ivec3 dims) {
  if (any(lessThan(q.xyz, ivec3(0)))) return -1;
  const ivec3 g = q.xyz / stride;
  if (any(greaterThanEqual(g, dims))) return -1;
  const int r = texelFetch(point_grid, (g.z * dims.y + g.y) * dims.x + g.x).r;
  return r >= 0 && texelFetch(point_coords, r) == q ? r : -1;
}
