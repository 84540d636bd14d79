// Shared by the plane_raster shaders: the inputs, the push constants, the pixel ray, the ray-plane hit,
// the in-plane polar coordinates, the radial boundary and the polar colour texture. Conventions:
// engine/ops/plane_raster.h.
layout(std430, binding = 0) readonly buffer Intrinsics { float intrinsics[]; };  // (V, 4): fx, fy, cx, cy
layout(std430, binding = 1) readonly buffer Poses { float poses[]; };            // (V, 4, 4) camera-to-world
layout(binding = 2) uniform samplerBuffer packed;  // (P, 3) rgba32f: (n, d), (c, reach), (u, extent) (plane_pack)
layout(std430, binding = 3) readonly buffer Radii { float radii[]; };    // (P, K)
layout(std430, binding = 4) readonly buffer Colours { float colours[]; };  // (P, T, R, 3)
layout(push_constant) uniform Push {
  uint views, height, width, planes, bins;
  uint pixel_begin, pixel_count;  // the pixels of this dispatch (backward chunks; forward: all)
  uint block_begin;               // the chunk's first block of BLOCK pixels (backward)
  float tau, near_t, parallel_eps;
  float bg_r, bg_g, bg_b;
  uint tex_t, tex_r;  // the colour texture's angular and radial texel counts (1, 1: one colour per plane)
  float soft;         // depth_softness γ: 0 the hard depth order, > 0 the soft one
} p;

const float kTwoPi = 6.283185307179586;
const float kCentreRadius = 1e-6;  // below this distance to the centre the angle carries no gradient
// Coverage floor: α = max(σ(z) - kAlphaFloor, 0) / (1 - kAlphaFloor), continuous, exactly 0 for
// z <= -kCullZ = -ln((1 - kAlphaFloor) / kAlphaFloor), so hits farther than reach + kCullZ·τ from the
// centre are dropped before the angle, the boundary and the sort.
const float kAlphaFloor = 1e-6;
const float kCullZ = 13.815509557963773;

vec3 plane_normal(uint i) { return texelFetch(packed, int(3u * i)).xyz; }
float plane_offset(uint i) { return texelFetch(packed, int(3u * i)).w; }
vec3 plane_centre(uint i) { return texelFetch(packed, int(3u * i + 1u)).xyz; }
float plane_reach(uint i) { return texelFetch(packed, int(3u * i + 1u)).w; }
vec3 plane_axis(uint i) { return texelFetch(packed, int(3u * i + 2u)).xyz; }
float texture_extent(uint i) { return texelFetch(packed, int(3u * i + 2u)).w; }
vec3 texel(uint i, uint t, uint j) {
  const uint e = 3u * ((i * p.tex_t + t) * p.tex_r + j);
  return vec3(colours[e], colours[e + 1u], colours[e + 2u]);
}
vec3 background() { return vec3(p.bg_r, p.bg_g, p.bg_b); }

// The ray of pixel `pix` (view-major, then row, then column): origin = camera centre, direction =
// R · ((x - cx) / fx, (y - cy) / fy, 1), pixel centres on integer coordinates (OpenCV), so the ray
// parameter of a hit is its camera z-depth.
void pixel_ray(uint pix, out vec3 o, out vec3 dir) {
  const uint hw = p.height * p.width, view = pix / hw, rem = pix - view * hw;
  const uint y = rem / p.width, x = rem - y * p.width;
  const uint a = 4u * view, m = 16u * view;
  const vec3 dc = vec3((float(x) - intrinsics[a + 2u]) / intrinsics[a], (float(y) - intrinsics[a + 3u]) / intrinsics[a + 1u], 1.0);
  dir = vec3(poses[m] * dc.x + poses[m + 1u] * dc.y + poses[m + 2u] * dc.z,
             poses[m + 4u] * dc.x + poses[m + 5u] * dc.y + poses[m + 6u] * dc.z,
             poses[m + 8u] * dc.x + poses[m + 9u] * dc.y + poses[m + 10u] * dc.z);
  o = vec3(poses[m + 3u], poses[m + 7u], poses[m + 11u]);
}

// Ray parameter of the hit with plane i (n·x + d = 0); false when the ray is within parallel_eps (cosine)
// of the plane or the hit is not beyond near_t.
bool hit_plane(uint i, vec3 o, vec3 dir, out float t) {
  const vec4 nd = texelFetch(packed, int(3u * i));
  const vec3 n = nd.xyz;
  const float den = dot(n, dir);
  t = 0.0;
  if (abs(den) <= p.parallel_eps * length(n) * length(dir)) return false;
  t = -(dot(n, o) + nd.w) / den;
  return t > p.near_t;
}

// Boundary radius at angle theta in [0, 2π): linear interpolation between bins k0 and k0 + 1 (mod K) of
// the samples at θ_k = 2πk / K; slope = d radius / d theta, w = the weight of bin k0 + 1.
float boundary_radius(uint i, float theta, out uint k0, out float w, out float slope) {
  float s = theta * float(p.bins) / kTwoPi;
  float f = floor(s);
  w = s - f;
  int k = int(f) % int(p.bins);
  if (k < 0) k += int(p.bins);
  k0 = uint(k);
  const uint k1 = (k0 + 1u) % p.bins;
  const float r0 = radii[i * p.bins + k0], r1 = radii[i * p.bins + k1];
  slope = (r1 - r0) * float(p.bins) / kTwoPi;
  return (1.0 - w) * r0 + w * r1;
}

// In-plane polar coordinates of the point x about the centre in the frame (u, v = n × u): r, theta in
// [0, 2π), and the in-plane coordinates (a, b) = ((x - c)·u, (x - c)·v).
void polar(uint i, vec3 x, out vec3 q, out float a, out float b, out float r, out float theta) {
  const vec3 u = plane_axis(i), v = cross(plane_normal(i), u);
  q = x - plane_centre(i);
  a = dot(q, u);
  b = dot(q, v);
  r = sqrt(a * a + b * b);
  theta = atan(b, a);
  if (theta < 0.0) theta += kTwoPi;
  if (theta >= kTwoPi) theta -= kTwoPi;
}

// Where plane i's colour at (theta, r) lies in its polar texture: texel (t, j) sits at θ_t = 2πt / T
// (periodic) and r_j = j · extent / (R - 1); r beyond extent (or R = 1, or extent <= 0) clamps to the last
// ring. t0, j0: the lower corner; wt, wr: the weights of t0 + 1 and j0 + 1.
struct TexelSpot {
  uint t0, t1, j0, j1;
  float wt, wr;
  float dst_dtheta, dsr_dr;  // d(texel coordinate) / d(theta, r); 0 where clamped
};

TexelSpot texel_spot(uint i, float theta, float r) {
  TexelSpot s;
  const float st = theta * float(p.tex_t) / kTwoPi, ft = floor(st);
  s.wt = st - ft;
  int t = int(ft) % int(p.tex_t);
  if (t < 0) t += int(p.tex_t);
  s.t0 = uint(t);
  s.t1 = (s.t0 + 1u) % p.tex_t;
  s.dst_dtheta = float(p.tex_t) / kTwoPi;
  const float extent = texture_extent(i), last = float(p.tex_r - 1u);
  const float sr = (p.tex_r > 1u && extent > 0.0) ? r * last / extent : last;
  if (sr >= last) {
    s.j0 = p.tex_r - 1u;
    s.wr = 0.0;
    s.dsr_dr = 0.0;
  } else {
    const float fr = floor(sr);
    s.j0 = uint(fr);
    s.wr = sr - fr;
    s.dsr_dr = last / extent;
  }
  s.j1 = min(s.j0 + 1u, p.tex_r - 1u);
  return s;
}

// The bilinear colour at the spot, with its derivatives to theta and r.
vec3 texture_colour(uint i, TexelSpot s, out vec3 dc_dtheta, out vec3 dc_dr) {
  const vec3 c00 = texel(i, s.t0, s.j0), c10 = texel(i, s.t1, s.j0);
  const vec3 c01 = texel(i, s.t0, s.j1), c11 = texel(i, s.t1, s.j1);
  dc_dtheta = s.dst_dtheta * ((1.0 - s.wr) * (c10 - c00) + s.wr * (c11 - c01));
  dc_dr = s.dsr_dr * ((1.0 - s.wt) * (c01 - c00) + s.wt * (c11 - c10));
  return (1.0 - s.wr) * ((1.0 - s.wt) * c00 + s.wt * c10) + s.wr * ((1.0 - s.wt) * c01 + s.wt * c11);
}

vec3 plane_colour(uint i, float theta, float r) {
  vec3 dth, dr;
  return texture_colour(i, texel_spot(i, theta, r), dth, dr);
}

float sigmoid(float z) { return 1.0 / (1.0 + exp(-z)); }
float coverage(float sig) { return max(sig - kAlphaFloor, 0.0) / (1.0 - kAlphaFloor); }

// The sorted hits of one pixel that can cover it (within reach + kCullZ·τ of their centre): ray
// parameters ascending, ties by plane index (insertion in plane order, strict comparison).
float hit_t[MAX_PLANES];
uint hit_id[MAX_PLANES];

uint gather_hits(vec3 o, vec3 dir) {
  uint count = 0u;
  for (uint i = 0u; i < p.planes; ++i) {
    float t;
    if (!hit_plane(i, o, dir, t)) continue;
    const vec4 cr = texelFetch(packed, int(3u * i + 1u));
    const vec3 u = plane_axis(i), q = o + t * dir - cr.xyz;
    const float a = dot(q, u), b = dot(q, cross(plane_normal(i), u));
    const float limit = max(cr.w + kCullZ * p.tau, 0.0);
    if (a * a + b * b >= limit * limit) continue;
    uint j = count;
    while (j > 0u && hit_t[j - 1u] > t) {
      hit_t[j] = hit_t[j - 1u];
      hit_id[j] = hit_id[j - 1u];
      --j;
    }
    hit_t[j] = t;
    hit_id[j] = i;
    ++count;
  }
  return count;
}

// Soft depth order: σ((t_k - t_j) / γ), how far hit j lies in front of hit k.
float in_front(float tk, float tj) { return sigmoid((tk - tj) / p.soft); }
