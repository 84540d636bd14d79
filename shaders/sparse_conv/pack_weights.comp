#version 450
#extension GL_GOOGLE_include_directive : require
#extension GL_EXT_control_flow_attributes : require
// Packs a convolution weight into the operand layout of sparse_conv/gather_rotate: rows of B^T,
//   packed[((ob * kc4 + kk4) * 8 + lane) * 4 + e] = B[k, c, o],  o = 8 ob + lane, 4 kk4 + e = k * Cp + c,
// zero where o >= Cout or c >= Cin (padding). B = W (K, Cin, Cout) for the forward; with TRANSPOSE,
// B[k, c, o] = W[k, o, c], the transposed weight of the input gradient (W is then (K, Cout, Cin)).
// One invocation per packed vec4: Cp is a multiple of 4, so its 4 values share k (one index split per
// invocation, not per float), read as r32f texels and stored as one rgba32f texel.
#include "index.glsl"
layout(local_size_x_id = 0) in;
layout(constant_id = 1) const bool TRANSPOSE = false;
layout(binding = 0) uniform samplerBuffer w;                   // r32f
layout(binding = 1, rgba32f) uniform writeonly imageBuffer packed;
layout(push_constant) uniform Push {
  uint total;  // packed floats
  uint cin;    // channels in of B
  uint cout;   // channels out of B
  uint cp;     // padded channels in per offset
  uint kc4;    // K * cp / 4
} p;
void main() {
  const uint idx4 = global_index();
  if (idx4 >= p.total / 4u) return;
  const uint lane = idx4 % 8u, t = idx4 / 8u;
  const uint kk = (t % p.kc4) * 4u, o = (t / p.kc4) * 8u + lane;
  const uint k = kk / p.cp, c0 = kk - k * p.cp;
  vec4 v = vec4(0.0);
  [[unroll]] for (uint e = 0; e < 4; ++e) {
    const uint c = c0 + e;
    if (o < p.cout && c < p.cin)
      v[e] = texelFetch(w, int(TRANSPOSE ? (k * p.cout + o) * p.cin + c : (k * p.cin + c) * p.cout + o)).x;
  }
  imageStore(packed, int(idx4), v);
}
