// The bilinear footprint of a point, shared by the bilinear_sample shaders (engine/ops/bilinear_sample.h).
//
// Pixel-centre convention (grid_sample with align_corners=True, as the back-projection): texel (x, y) is
// centred on the integer coordinates (x, y). A point (x, y) reads the taps corner + (dx, dy), dx, dy in
// {0, 1}, corner = floor(x, y), with weights (dx ? fx : 1 - fx) · (dy ? fy : 1 - fy). Zeros padding: taps
// outside the image read 0. Border padding: the point is first clamped to [0, W-1] x [0, H-1].
//
// Before including, declare uint p.height, p.width, p.channels, p.quads (= ceil(C / 4)), p.border (1:
// border padding) and bool FEATURES_VEC4 (C % 4 == 0: channel rows are read as rgba32f texels).
#ifndef UNIPLANE_BILINEAR_SAMPLE_TAPS_GLSL
#define UNIPLANE_BILINEAR_SAMPLE_TAPS_GLSL

// The corner and fractions of point xy. False when no tap can contribute: a NaN coordinate, or (zeros
// padding) a point at least one pixel outside the image. corner.x then lies in [-1, W-1].
bool point_taps(vec2 xy, out ivec2 corner, out vec2 frac) {
  const vec2 hi = vec2(float(p.width) - 1.0, float(p.height) - 1.0);
  corner = ivec2(0);
  frac = vec2(0.0);
  if (p.border != 0u) {
    if (any(isnan(xy))) return false;
    xy = clamp(xy, vec2(0.0), hi);
  } else if (!(xy.x > -1.0 && xy.y > -1.0 && xy.x < hi.x + 1.0 && xy.y < hi.y + 1.0)) {
    return false;  // the comparisons also reject NaN and infinities
  }
  const vec2 f = floor(xy);
  corner = ivec2(f);
  frac = xy - f;
  return true;
}

bool tap_inside(const ivec2 t) {
  return t.x >= 0 && t.y >= 0 && t.x < int(p.width) && t.y < int(p.height);
}

// Channels 4q .. 4q+3 of row `row` of a (rows, C) channels-last buffer (channels >= C read as 0).
vec4 quad_of(samplerBuffer buf, const uint row, const uint q) {
  if (FEATURES_VEC4) return texelFetch(buf, int(row * p.quads + q));
  const uint base = row * p.channels + 4u * q;
  vec4 r = vec4(0.0);
  [[unroll]] for (uint k = 0u; k < 4u; ++k)
    if (4u * q + k < p.channels) r[k] = texelFetch(buf, int(base + k)).r;
  return r;
}

// Channels 4q .. 4q+3 of tap t of image n, 0 outside the image.
vec4 tap_quad(samplerBuffer image, const uint n, const ivec2 t, const uint q) {
  if (!tap_inside(t)) return vec4(0.0);
  return quad_of(image, (n * p.height + uint(t.y)) * p.width + uint(t.x), q);
}

#endif
