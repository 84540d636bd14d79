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
// Adds v to (acc) or writes it over the channels [c, c + 4) that exist of an r32f storage texel buffer.
#define IMAGE_STORE4(img, row, c, v, acc)                                                                 \
  {                                                                                                       \
    const int base_ = int((row) * channels + (c));                                                        \
    imageStore(img, base_, vec4((acc ? imageLoad(img, base_).x : 0.0) + v.x));                            \
    if ((c) + 1 < channels) imageStore(img, base_ + 1, vec4((acc ? imageLoad(img, base_ + 1).x : 0.0) + v.y)); \
    if ((c) + 2 < channels) imageStore(img, base_ + 2, vec4((acc ? imageLoad(img, base_ + 2).x : 0.0) + v.z)); \
    if ((c) + 3 < channels) imageStore(img, base_ + 3, vec4((acc ? imageLoad(img, base_ + 3).x : 0.0) + v.w)); \
  }
