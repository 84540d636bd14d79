// Per (chunk of CHUNK rows, texel column): a = sum dy xhat and b = sum dy over the chunk's rows, the
// invocations of a chunk side by side so the lanes fetch neighbouring texels. Fixed chunks, fixed order.
#include "layer_norm_common.glsl"
layout(constant_id = 2) const uint CHUNK = 256;
layout(binding = 2) uniform samplerBuffer dy;
layout(binding = 3) uniform samplerBuffer mean_in;
layout(binding = 4) uniform samplerBuffer rstd_in;
layout(std430, binding = 5) writeonly buffer Part { vec2 part[]; };  // (chunks, C): (a, b)
void main() {
  const uint i = global_index();
  if (i >= p.cols * p.chunks) return;
  const uint chunk = i / p.cols, col = i - chunk * p.cols;
  const uint r0 = chunk * CHUNK, r1 = min(r0 + CHUNK, p.rows);
  VEC a = VEC(0.0), b = VEC(0.0);
  for (uint r = r0; r < r1; ++r) {
    const int t = int(r * p.cols + col);
    const VEC d = FETCH(dy, t);
    a += d * ((load(t) - texelFetch(mean_in, int(r)).x) * texelFetch(rstd_in, int(r)).x);
    b += d;
  }
  const uint o = chunk * p.channels + col * W;
  [[unroll]] for (uint j = 0; j < W; ++j) part[o + j] = vec2(COMP(a, j), COMP(b, j));
}
