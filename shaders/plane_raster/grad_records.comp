#version 450
#extension GL_GOOGLE_include_directive : require
// Backward, pass 1: one invocation per pixel of the chunk [pixel_begin, pixel_begin + pixel_count) writes
// one record per hit with α > 0 at records (pixel, slot, 20 floats), slots from 0 in back-to-front order:
//   dn (3), dd, dc (3), du (3), dL/d(the hit's colour) (3), d radius bin k0, d radius bin k0 + 1,
//   k0 (uint bits), the texel corner t0 | j0 << 16 (uint bits), wt, wr, 0,
// and slot_of (pixel, plane) = that plane's slot, or 0xffffffff where it has no record.
// Hits are re-gathered and composited as in the forward; the walk back to front uses R_i, the colour
// behind hit i seen through the hits behind it,
//   R_{N-1} = bg,  R_{i-1} = α_i c_i + (1 - α_i) R_i,
// so dL/dα_i = T_i g·(c_i - R_i) and dL/dc_i = T_i α_i g without dividing by 1 - α_i (pass 2 spreads
// dL/dc_i over the four bilinear texels). The texture's colour also moves with θ and r: its derivatives join
// the boundary's in dL/dθ and dL/dr. The hard depth order is piecewise constant and carries no gradient.
// With p.soft = γ > 0 (T_k = Π_{j≠k} f_kj, f_kj = 1 - α_j s_kj, s_kj = σ((t_k - t_j) / γ), background
// B = Π (1 - α_j)): dL/dc_k = α_k T_k g; dL/dα_i = T_i g·c_i - Σ_{k≠i} α_k g·c_k s_ki Π_{j≠k,i} f_kj -
// g·bg Π_{j≠i} (1 - α_j); and the order's own dL/dt joins the hit's ray parameter gradient: each pair (k, j)
// adds ∓ α_k g·c_k α_j s_kj (1 - s_kj) / γ Π_{l≠k,j} f_kl to t_k and t_j. Products leave factors out
// instead of dividing by them (they may be 0).
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const uint MAX_PLANES = 1;
#include "raster_common.glsl"
layout(std430, binding = 5) readonly buffer GradColour { float grad_colour[]; };  // (V, H, W, 3)
layout(std430, binding = 6) writeonly buffer Records { float records[]; };      // (chunk, P, 20)
layout(std430, binding = 7) writeonly buffer SlotOf { uint slot_of[]; };        // (chunk, P)

float hit_alpha[MAX_PLANES];
float hit_trans[MAX_PLANES];
float hit_g[MAX_PLANES];       // soft order: g·c_k
float hit_dalpha[MAX_PLANES];  // soft order: dL/dα_k
float hit_wcol[MAX_PLANES];    // soft order: α_k T_k (dL/dc_k = α_k T_k g)
float hit_dt[MAX_PLANES];      // soft order: the order's dL/dt_k

// Π_{j≠k, j≠skip} (1 - α_j s_kj) of the soft order (skip = count: leave out k only).
float soft_product(uint k, uint skip, uint count) {
  float prod = 1.0;
  for (uint j = 0u; j < count; ++j)
    if (j != k && j != skip) prod *= 1.0 - hit_alpha[j] * in_front(hit_t[k], hit_t[j]);
  return prod;
}

void main() {
  const uint l = global_index();
  if (l >= p.pixel_count) return;
  const uint pix = p.pixel_begin + l;
  for (uint i = 0u; i < p.planes; ++i) slot_of[l * p.planes + i] = 0xffffffffu;
  vec3 o, dir;
  pixel_ray(pix, o, dir);
  const uint count = gather_hits(o, dir);
  float trans = 1.0;
  for (uint k = 0u; k < count; ++k) {
    const uint i = hit_id[k];
    vec3 q;
    float a, b, r, theta, w, slope;
    uint k0;
    polar(i, o + hit_t[k] * dir, q, a, b, r, theta);
    const float alpha = coverage(sigmoid((boundary_radius(i, theta, k0, w, slope) - r) / p.tau));
    hit_alpha[k] = alpha;
    hit_trans[k] = trans;
    trans *= 1.0 - alpha;
  }
  const vec3 g = vec3(grad_colour[3u * pix], grad_colour[3u * pix + 1u], grad_colour[3u * pix + 2u]);
  if (p.soft > 0.0) {
    const float gbg = dot(g, background());
    for (uint k = 0u; k < count; ++k) {
      hit_g[k] = 0.0;
      hit_dt[k] = 0.0;
      if (hit_alpha[k] <= 0.0) continue;
      const uint i = hit_id[k];
      vec3 q;
      float a, b, r, theta;
      polar(i, o + hit_t[k] * dir, q, a, b, r, theta);
      hit_g[k] = dot(g, plane_colour(i, theta, r));
    }
    for (uint k = 0u; k < count; ++k) {
      hit_wcol[k] = hit_alpha[k] * soft_product(k, count, count);
      float others = 1.0;  // Π_{j≠k} (1 - α_j)
      for (uint j = 0u; j < count; ++j)
        if (j != k) others *= 1.0 - hit_alpha[j];
      hit_dalpha[k] = soft_product(k, count, count) * hit_g[k] - gbg * others;
    }
    for (uint k = 0u; k < count; ++k) {
      if (hit_alpha[k] <= 0.0) continue;
      const float gk = hit_alpha[k] * hit_g[k];
      for (uint j = 0u; j < count; ++j) {
        if (j == k || hit_alpha[j] <= 0.0) continue;
        const float s = in_front(hit_t[k], hit_t[j]), rest = soft_product(k, j, count);
        hit_dalpha[j] -= gk * s * rest;
        const float dtk = -gk * hit_alpha[j] * s * (1.0 - s) / p.soft * rest;
        hit_dt[k] += dtk;
        hit_dt[j] -= dtk;
      }
    }
  }
  vec3 behind = background();
  uint written = 0u;
  for (uint kk = count; kk > 0u; --kk) {
    const uint k = kk - 1u, i = hit_id[k];
    const float alpha = hit_alpha[k], tr = hit_trans[k], t = hit_t[k];
    if (alpha <= 0.0) continue;  // below the coverage floor: no colour, no gradient, nothing behind changes
    const vec3 n = plane_normal(i), u = plane_axis(i), v = cross(n, u);
    const vec3 x = o + t * dir;
    vec3 q;
    float a, b, r, theta, w, slope;
    uint k0;
    polar(i, x, q, a, b, r, theta);
    const float sig = sigmoid((boundary_radius(i, theta, k0, w, slope) - r) / p.tau);
    const TexelSpot spot = texel_spot(i, theta, r);
    vec3 dc_dtheta, dc_dr;
    const vec3 col = texture_colour(i, spot, dc_dtheta, dc_dr);
    const vec3 dcol = p.soft > 0.0 ? hit_wcol[k] * g : tr * alpha * g;
    const float dalpha = p.soft > 0.0 ? hit_dalpha[k] : tr * dot(g, col - behind);
    behind = alpha * col + (1.0 - alpha) * behind;
    const float dz = dalpha * sig * (1.0 - sig) / ((1.0 - kAlphaFloor) * p.tau);  // dL/d(f_b - r)
    // dL/dr and dL/dθ: through the coverage (z = (f_b(θ) - r) / τ) and the texture.
    const float lr = -dz + dot(dcol, dc_dr), ltheta = dz * slope + dot(dcol, dc_dtheta);
    // r and θ to the in-plane coordinates (a, b).
    float ga = 0.0, gb = 0.0;
    if (r > 0.0) {
      ga = lr * a / r;
      gb = lr * b / r;
    }
    if (r > kCentreRadius) {
      const float dtheta = ltheta / (r * r);
      ga -= dtheta * b;
      gb += dtheta * a;
    }
    // a = q·u, b = q·(n × u) = u·(q × n) = n·(u × q), q = x - c, x = o + t dir, t = -(n·o + d) / (n·dir).
    const vec3 dq = ga * u + gb * v;
    const vec3 du = ga * q + gb * cross(q, n);
    const float den = dot(n, dir);
    const float dt = dot(dq, dir) + (p.soft > 0.0 ? hit_dt[k] : 0.0);
    const vec3 dn = gb * cross(u, q) - dt * x / den;
    const float dd = -dt / den;
    const uint rec = (l * p.planes + written) * 20u;
    records[rec] = dn.x;
    records[rec + 1u] = dn.y;
    records[rec + 2u] = dn.z;
    records[rec + 3u] = dd;
    records[rec + 4u] = -dq.x;
    records[rec + 5u] = -dq.y;
    records[rec + 6u] = -dq.z;
    records[rec + 7u] = du.x;
    records[rec + 8u] = du.y;
    records[rec + 9u] = du.z;
    records[rec + 10u] = dcol.x;
    records[rec + 11u] = dcol.y;
    records[rec + 12u] = dcol.z;
    records[rec + 13u] = dz * (1.0 - w);
    records[rec + 14u] = dz * w;
    records[rec + 15u] = uintBitsToFloat(k0);
    records[rec + 16u] = uintBitsToFloat(spot.t0 | (spot.j0 << 16u));
    records[rec + 17u] = spot.wt;
    records[rec + 18u] = spot.wr;
    records[rec + 19u] = 0.0;
    slot_of[l * p.planes + i] = written;
    ++written;
  }
}
