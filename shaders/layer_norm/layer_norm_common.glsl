// Shared by the layer-norm shaders. x (rows, C) row-major, normalised over each row's C channels, read as
// C / W texels of W floats (W = 4: rgba32f, C % 4 == 0; W = 1: r32f). The including .comp defines W,
// VEC, COMP(v, j), OUT_FORMAT, FETCH(t, i) and LOAD(img, i). With kResidual the normalised input is
// x + residual (the decoder's post-norm), recomputed where needed rather than stored.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool kResidual = false;
layout(push_constant) uniform Push {
  uint rows;
  uint cols;  // C / W texels per row
  uint channels;
  uint chunks;  // ceil(rows / CHUNK): parameter-gradient partials
  float eps;
  uint accumulate;  // grad_finish: bit 0 adds to dgamma, bit 1 to dbeta
} p;

float hsum(float v) { return v; }
float hsum(vec4 v) { return dot(v, vec4(1.0)); }

// The normalised input, bindings 0 and 1 of every layer-norm shader: v = x (+ residual, same layout; any
// buffer when !kResidual).
layout(binding = 0) uniform samplerBuffer x;
layout(binding = 1) uniform samplerBuffer residual;
VEC load(int t) {
  VEC v = FETCH(x, t);
  if (kResidual) v += FETCH(residual, t);
  return v;
}
