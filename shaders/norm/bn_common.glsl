// Shared by the batch-norm row passes: BN_T is float (any C; storage buffers) or vec4 (BN_VEC4: C % 4 ==
// 0, four channels per invocation, the M x C operands as rgba32f texel buffers, which CPU devices read and
// write faster than storage buffers; the per-channel vectors stay vec4 storage buffers). ACT is the
// activation fused after the normalisation (activation.glsl codes), applied per component.
#ifndef UNIPLANE_BN_COMMON_GLSL
#define UNIPLANE_BN_COMMON_GLSL
#include "activation_grad.glsl"
#include "index.glsl"
#ifdef BN_VEC4
#define BN_T vec4
#else
#define BN_T float
#endif
layout(constant_id = 1) const uint ACT = 0;
float bn_act(float h) { return apply_activation(h, ACT); }
vec4 bn_act(vec4 h) {
  return vec4(apply_activation(h.x, ACT), apply_activation(h.y, ACT), apply_activation(h.z, ACT),
              apply_activation(h.w, ACT));
}
// d act / d h at h (relu / relu6: 0 at the kinks, as ops::activation_backward).
float bn_act_grad(float h) { return activation_grad(h, ACT); }
vec4 bn_act_grad(vec4 h) {
  return vec4(activation_grad(h.x, ACT), activation_grad(h.y, ACT), activation_grad(h.z, ACT),
              activation_grad(h.w, ACT));
}
#endif
