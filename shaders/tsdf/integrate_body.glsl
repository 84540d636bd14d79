// Shared body of tsdf/integrate and tsdf/integrate_color (define TSDF_WITH_COLOR before including).
// One invocation per voxel of one slab (whole z-layers of the volume, x fastest): project the voxel's
// sample point into the depth map, take the nearest pixel's depth, and fold the truncated projective
// signed distance into the running weighted average (KinectFusion; andyzeng/tsdf-fusion). Behind the
// surface (sdf < 0) the update is cut at −behind (≤ trunc), and with `dropoff` its weight falls as
// 1 + sdf / trunc: a view that grazes a convex edge sees free space just past the edge as "behind" the
// surface, and these rules keep such projective (non-Euclidean) distances from moving the surface.
// Colour is averaged with the same per-view weights, but only from pixels within the band (own weight).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(binding = 0) uniform samplerBuffer depth;  // r32f, H*W metres, <= 0: no depth
#ifdef TSDF_WITH_COLOR
layout(binding = 1) uniform usamplerBuffer color;  // r32ui, H*W packed 0x00BBGGRR
layout(r32f, binding = 2) uniform imageBuffer tsdf;
layout(r32f, binding = 3) uniform imageBuffer weight;
layout(r32ui, binding = 4) uniform uimageBuffer vcolor;
layout(r32f, binding = 5) uniform imageBuffer cweight;  // the colour average's own weight
#else
layout(r32f, binding = 1) uniform imageBuffer tsdf;
layout(r32f, binding = 2) uniform imageBuffer weight;
#endif
layout(push_constant) uniform Push {
  // Camera-space position of voxel (i, j, k) = base + i·step_x + j·step_y + k·step_z (w unused): the
  // host folds origin, voxel size and the world-to-camera transform into these.
  vec4 base;
  vec4 step_x;
  vec4 step_y;
  vec4 step_z;
  vec4 intr;    // fx, fy, cx, cy
  uint nx, ny;  // volume size along x and y
  uint z0;      // first z-layer of this slab
  uint count;   // voxels in this slab
  uint width, height;
  float trunc;       // metres
  float max_weight;  // 0: no cap
  float behind;      // metres (≤ trunc): voxels with sdf < −behind are skipped
  uint dropoff;      // 1: weight 1 + sdf / trunc for sdf < 0, else 1
} p;

void main() {
  const uint i = global_index();
  if (i >= p.count) return;
  const uint x = i % p.nx;
  const uint yz = i / p.nx;
  const uint y = yz % p.ny;
  const uint z = p.z0 + yz / p.ny;
  const vec3 c = p.base.xyz + float(x) * p.step_x.xyz + float(y) * p.step_y.xyz + float(z) * p.step_z.xyz;
  if (!(c.z > 1e-6)) return;
  const float u = p.intr.x * c.x / c.z + p.intr.z;
  const float v = p.intr.y * c.y / c.z + p.intr.w;
  // Nearest pixel; the comparisons also reject NaN and values that would overflow int.
  if (!(u >= -0.5 && u < float(p.width) - 0.5 && v >= -0.5 && v < float(p.height) - 0.5)) return;
  const uint pu = min(uint(floor(u + 0.5)), p.width - 1u);
  const uint pv = min(uint(floor(v + 0.5)), p.height - 1u);
  const uint pix = pv * p.width + pu;
  const float d = texelFetch(depth, int(pix)).r;
  if (!(d > 0.0)) return;
  const float sdf = d - c.z;
  if (sdf < -p.behind) return;
  const float obs = min(1.0, sdf / p.trunc);
  const float w_obs = p.dropoff != 0u ? 1.0 + min(obs, 0.0) : 1.0;
  if (!(w_obs > 0.0)) return;
  const int vi = int(i);
  const float w_old = imageLoad(weight, vi).r;
  const float t_old = imageLoad(tsdf, vi).r;
  const float w_sum = w_old + w_obs;
  imageStore(tsdf, vi, vec4((t_old * w_old + obs * w_obs) / w_sum));
  imageStore(weight, vi, vec4(p.max_weight > 0.0 ? min(w_sum, p.max_weight) : w_sum));
#ifdef TSDF_WITH_COLOR
  // Colour only from a pixel whose surface is within the band of the voxel (sdf < trunc): a free voxel
  // near an edge also sees, past the edge, a far surface whose paint is not its own.
  if (!(sdf < p.trunc)) return;
  const uint c_obs = texelFetch(color, int(pix)).r;
  const uint c_old = imageLoad(vcolor, vi).r;
  const float cw_old = imageLoad(cweight, vi).r;
  const float cw_sum = cw_old + w_obs;
  uint packed = 0u;
  for (uint s = 0u; s < 24u; s += 8u) {
    const float o = float((c_old >> s) & 255u);
    const float n = float((c_obs >> s) & 255u);
    const uint m = uint(min(floor((o * cw_old + n * w_obs) / cw_sum + 0.5), 255.0));
    packed |= m << s;
  }
  imageStore(vcolor, vi, uvec4(packed));
  imageStore(cweight, vi, vec4(p.max_weight > 0.0 ? min(cw_sum, p.max_weight) : cw_sum));
#endif
}
