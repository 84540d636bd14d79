#version 450
#extension GL_GOOGLE_include_directive : require
// Ray-casts one frame of a synthetic scene: per pixel the first plane hit by the ray through the pixel
// centre gives depth (camera z, metres; 0 = no hit) and the plane id (-1 = none); colour is the mean of
// COLOR_SAMPLES rays (1: the centre ray, 4: a rotated grid), Lambertian under point lights plus ambient,
// with optional hard shadows (per light, computed at the centre ray's hit and shared by the samples that
// hit the same plane). Radiance is linear (the finish shader applies the camera response).
//
// planes  (rgba32f, 7 texels per plane): [n, d] [origin, first piece] [u, piece count] [v, texture]
//                                        [tint rgb, id] [texture offset ab, 0, 0] [bounds a0 b0 a1 b1]
// pieces  (rgba32f, 8 texels per piece): edge lines (ea, eb, ec, 0), inside when ea·a + eb·b + ec >= 0;
//                                        unused edges are (0, 0, 1, 0)
// texinfo (rgba32f, 2 texels per texture): [atlas offset, width, height, mirror] [1/metres per repeat uv, 0,
// 0] lights  (rgba32f, 2 texels per light): [position, intensity] [colour rgb, 0] atlas: RGBA8 texels of
// every texture (linear albedo), row-major, top row first.
#include "index.glsl"
#include "ray_plane.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const int COLOR_SAMPLES = 4;
layout(constant_id = 2) const bool SHADOWS = true;
layout(binding = 0) uniform samplerBuffer planes;
layout(binding = 1) uniform samplerBuffer pieces;
layout(binding = 2) uniform samplerBuffer texinfo;
layout(binding = 3) uniform samplerBuffer lights;
layout(std430, binding = 4) readonly buffer Atlas {
  uint atlas[];
};
layout(std430, binding = 5) writeonly buffer Radiance {
  vec4 radiance[];
};
layout(std430, binding = 6) writeonly buffer Depth {
  float depth[];
};
layout(std430, binding = 7) writeonly buffer Ids {
  int ids[];
};
layout(push_constant) uniform Push {
  vec4 right;  // camera x axis in the world; w: camera centre x
  vec4 down;   // camera y axis; w: centre y
  vec4 fwd;    // camera z axis; w: centre z
  vec4 intr;   // fx, fy, cx, cy
  uint width, height, plane_count, light_count;
  float ambient, softening, pad0, pad1;
}
p;

const float kNear = 1e-3;     // rays start 1 mm in front of the camera
const float kEdgeTol = 2e-5;  // points this close outside a piece's edge still count (no cracks)

struct Hit {
  float t;
  int plane;
  vec2 ab;
};

const int kPlaneTexels = 7;

bool inside_plane(int plane, vec2 ab, vec4 og, vec4 uu) {
  vec4 bounds = texelFetch(planes, kPlaneTexels * plane + 6);
  if (any(lessThan(ab, bounds.xy)) || any(greaterThan(ab, bounds.zw))) return false;
  int first = int(og.w), count = int(uu.w);
  for (int k = 0; k < count; ++k) {
    bool in_piece = true;
    for (int e = 0; e < 8 && in_piece; ++e)
      in_piece = edge_distance(texelFetch(pieces, (first + k) * 8 + e).xyz, ab) >= -kEdgeTol;
    if (in_piece) return true;
  }
  return false;
}

Hit cast_ray(vec3 o, vec3 dir, float t_max) {
  Hit h;
  h.t = t_max;
  h.plane = -1;
  h.ab = vec2(0.0);
  for (int i = 0; i < int(p.plane_count); ++i) {
    vec4 nd = texelFetch(planes, kPlaneTexels * i);
    float t = ray_plane_t(o, dir, nd.xyz, nd.w);
    if (!(t > kNear && t < h.t)) continue;
    vec4 og = texelFetch(planes, kPlaneTexels * i + 1);
    vec4 uu = texelFetch(planes, kPlaneTexels * i + 2);
    vec4 vv = texelFetch(planes, kPlaneTexels * i + 3);
    vec2 ab = plane_coords(o + t * dir, og.xyz, uu.xyz, vv.xyz);
    if (inside_plane(i, ab, og, uu)) {
      h.t = t;
      h.plane = i;
      h.ab = ab;
    }
  }
  return h;
}

// True when some plane blocks the segment from x to x + seg (exclusive of both ends).
bool occluded(vec3 x, vec3 seg) {
  for (int i = 0; i < int(p.plane_count); ++i) {
    vec4 nd = texelFetch(planes, kPlaneTexels * i);
    float t = ray_plane_t(x, seg, nd.xyz, nd.w);
    if (!(t > 1e-4 && t < 0.999)) continue;
    vec4 og = texelFetch(planes, kPlaneTexels * i + 1);
    vec4 uu = texelFetch(planes, kPlaneTexels * i + 2);
    vec4 vv = texelFetch(planes, kPlaneTexels * i + 3);
    if (inside_plane(i, plane_coords(x + t * seg, og.xyz, uu.xyz, vv.xyz), og, uu)) return true;
  }
  return false;
}

vec3 atlas_texel(int offset, int w, int x, int y) {
  return unpackUnorm4x8(atlas[offset + y * w + x]).rgb;
}

// Bilinear lookup at plane position m (metres), repeated or mirrored.
vec3 sample_texture(int tex, vec2 m) {
  vec4 info = texelFetch(texinfo, 2 * tex);
  vec4 scale = texelFetch(texinfo, 2 * tex + 1);
  int offset = int(info.x), w = int(info.y), h = int(info.z);
  vec2 size = vec2(w, h);
  vec2 st = m * scale.xy;
  bool mirror = info.w > 0.5;
  st = mirror ? 1.0 - abs(1.0 - mod(st, 2.0)) : fract(st);
  vec2 q = st * size - 0.5;
  vec2 q0 = floor(q);
  vec2 f = q - q0;
  ivec2 i0 = ivec2(q0), i1 = i0 + 1;
  if (mirror) {
    i0 = clamp(i0, ivec2(0), ivec2(w - 1, h - 1));
    i1 = clamp(i1, ivec2(0), ivec2(w - 1, h - 1));
  } else {
    i0 = (i0 + ivec2(w, h)) % ivec2(w, h);
    i1 = i1 % ivec2(w, h);
  }
  vec3 a = mix(atlas_texel(offset, w, i0.x, i0.y), atlas_texel(offset, w, i1.x, i0.y), f.x);
  vec3 b = mix(atlas_texel(offset, w, i0.x, i1.y), atlas_texel(offset, w, i1.x, i1.y), f.x);
  return mix(a, b, f.y);
}

// Shadows of the centre ray's hit, per light: bit l of `known` says bit l of `blocked` holds whether
// light l is blocked there. Samples that hit the centre's plane reuse them (shadow edges are then
// resolved per pixel, geometry edges still per sample): shadow rays are most of the cost.
struct Shadows {
  int plane;
  uint known, blocked;
};

Shadows centre_shadows(Hit h, vec3 o, vec3 dir) {
  Shadows s;
  s.plane = h.plane;
  s.known = 0u;
  s.blocked = 0u;
  if (!SHADOWS || h.plane < 0) return s;
  vec3 n = texelFetch(planes, kPlaneTexels * h.plane).xyz;
  vec3 x = o + h.t * dir;
  vec3 nf = dot(n, dir) < 0.0 ? n : -n;
  for (int l = 0; l < int(p.light_count); ++l) {
    vec3 L = texelFetch(lights, 2 * l).xyz - x;
    if (dot(nf, L) <= 0.0) continue;
    s.known |= 1u << uint(l);
    if (occluded(x, L)) s.blocked |= 1u << uint(l);
  }
  return s;
}

vec3 shade(Hit h, vec3 o, vec3 dir, Shadows cache) {
  if (h.plane < 0) return vec3(0.0);
  int base = kPlaneTexels * h.plane;
  vec3 n = texelFetch(planes, base).xyz;
  vec4 vv = texelFetch(planes, base + 3);
  vec4 tint = texelFetch(planes, base + 4);
  vec2 off = texelFetch(planes, base + 5).xy;
  vec3 albedo = sample_texture(int(vv.w), h.ab + off) * tint.rgb;
  vec3 x = o + h.t * dir;
  vec3 nf = dot(n, dir) < 0.0 ? n : -n;
  vec3 irradiance = vec3(p.ambient);
  for (int l = 0; l < int(p.light_count); ++l) {
    vec4 pos = texelFetch(lights, 2 * l);
    vec3 color = texelFetch(lights, 2 * l + 1).rgb;
    vec3 L = pos.xyz - x;
    float d2 = dot(L, L);
    float cosine = dot(nf, L) * inversesqrt(d2);
    if (cosine <= 0.0) continue;
    if (SHADOWS) {
      uint bit = 1u << uint(l);
      bool blocked = (h.plane == cache.plane && (cache.known & bit) != 0u) ? (cache.blocked & bit) != 0u
                                                                           : occluded(x, L);
      if (blocked) continue;
    }
    irradiance += color * (pos.w * cosine / (d2 + p.softening));
  }
  return albedo * irradiance;
}

vec3 ray_dir(uint x, uint y, vec2 offset) {
  vec2 c = (vec2(x, y) + offset - p.intr.zw) / p.intr.xy;
  return c.x * p.right.xyz + c.y * p.down.xyz + p.fwd.xyz;  // camera z = 1: t is the depth
}

void main() {
  uint idx = global_index();
  if (idx >= p.width * p.height) return;
  uint x = idx % p.width, y = idx / p.width;
  vec3 o = vec3(p.right.w, p.down.w, p.fwd.w);
  vec3 d0 = ray_dir(x, y, vec2(0.0));
  Hit centre = cast_ray(o, d0, 1e30);
  depth[idx] = centre.plane >= 0 ? centre.t : 0.0;
  ids[idx] = centre.plane >= 0 ? int(texelFetch(planes, kPlaneTexels * centre.plane + 4).w) : -1;
  Shadows cache = centre_shadows(centre, o, d0);
  vec3 sum = vec3(0.0);
  if (COLOR_SAMPLES == 4) {
    const vec2 grid[4] =
        vec2[4](vec2(0.125, -0.375), vec2(0.375, 0.125), vec2(-0.125, 0.375), vec2(-0.375, -0.125));
    for (int s = 0; s < 4; ++s) {
      vec3 d = ray_dir(x, y, grid[s]);
      sum += shade(cast_ray(o, d, 1e30), o, d, cache);
    }
    sum *= 0.25;
  } else {
    sum = shade(centre, o, d0, cache);
  }
  radiance[idx] = vec4(sum, 1.0);
}
