// Four channels [c, c + 4) of row-major (rows, C) float features in a texel buffer, zero past C: one rgba32f
// fetch when C % 4 == 0 (kVec4, the buffer bound as rgba32f), else up to four r32f fetches. Texel fetches
// are the cheap per-lane gather on CPU devices (research/lavapipe-perf.md). Needs `channels` (C).
layout(constant_id = 1) const bool kVec4 = false;
vec4 load4(samplerBuffer t, uint row, uint c) {
  const int b = int(row * channels + c);
  if (kVec4) return texelFetch(t, b >> 2);
  return vec4(texelFetch(t, b).r, c + 1 < channels ? texelFetch(t, b + 1).r : 0.0,
              c + 2 < channels ? texelFetch(t, b + 2).r : 0.0, c + 3 < channels ? texelFetch(t, b + 3).r : 0.0);
}
// Writes v to the channels [c, c + 4) that exist of an r32f storage texel buffer (cheaper per-lane
// stores than an SSBO on CPU devices).
#define IMAGE_WRITE4(img, row, c, v)                                          \
  {                                                                           \
    const int base_ = int((row) * channels + (c));                            \
    imageStore(img, base_, vec4(v.x));                                        \
    if ((c) + 1 < channels) imageStore(img, base_ + 1, vec4(v.y));            \
    if ((c) + 2 < channels) imageStore(img, base_ + 2, vec4(v.z));            \
    if ((c) + 3 < channels) imageStore(img, base_ + 3, vec4(v.w));            \
  }
// Adds v to (acc) or writes it over the channels [c, c + 4) that exist of an r32f storage texel buffer; a
// real branch (acc is uniform), so the plain write never loads.
#define IMAGE_STORE4(img, row, c, v, acc)                                                          \
  {                                                                                                \
    if (acc) {                                                                                     \
      const int base_ = int((row) * channels + (c));                                               \
      imageStore(img, base_, vec4(imageLoad(img, base_).x + v.x));                                 \
      if ((c) + 1 < channels) imageStore(img, base_ + 1, vec4(imageLoad(img, base_ + 1).x + v.y)); \
      if ((c) + 2 < channels) imageStore(img, base_ + 2, vec4(imageLoad(img, base_ + 2).x + v.z)); \
      if ((c) + 3 < channels) imageStore(img, base_ + 3, vec4(imageLoad(img, base_ + 3).x + v.w)); \
    } else {                                                                                       \
      IMAGE_WRITE4(img, row, c, v);                                                                \
    }                                                                                              \
  }
// The output store: rgba32f texels (VEC4_OUT, C % 4 == 0, one store per 4 channels) or r32f scalars; the
// including .comp defines OUT_FORMAT to match before the body.
#ifdef VEC4_OUT
#define STORE_OUT(img, row, c, v, acc)                        \
  {                                                           \
    const int t_ = int(((row) * channels + (c)) >> 2);        \
    if (acc)                                                  \
      imageStore(img, t_, imageLoad(img, t_) + v);            \
    else                                                      \
      imageStore(img, t_, v);                                 \
  }
#else
#define STORE_OUT(img, row, c, v, acc) IMAGE_STORE4(img, row, c, v, acc)
#endif
