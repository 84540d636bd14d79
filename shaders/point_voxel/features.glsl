// Four channels [c, c + 4) of row-major (rows, C) float features, zero past C. Needs `channels` (C).
#define LOAD4(buf, row, c)                                                                    \
  vec4(buf[(row) * channels + (c)], (c) + 1 < channels ? buf[(row) * channels + (c) + 1] : 0.0, \
       (c) + 2 < channels ? buf[(row) * channels + (c) + 2] : 0.0,                            \
       (c) + 3 < channels ? buf[(row) * channels + (c) + 3] : 0.0)
// Writes (or adds) v to the channels [c, c + 4) that exist.
#define STORE4(buf, row, c, v, acc)                                                         \
  {                                                                                         \
    const uint base_ = (row) * channels + (c);                                              \
    buf[base_] = (acc ? buf[base_] : 0.0) + v.x;                                            \
    if ((c) + 1 < channels) buf[base_ + 1] = (acc ? buf[base_ + 1] : 0.0) + v.y;            \
    if ((c) + 2 < channels) buf[base_ + 2] = (acc ? buf[base_ + 2] : 0.0) + v.z;            \
    if ((c) + 3 < channels) buf[base_ + 3] = (acc ? buf[base_ + 3] : 0.0) + v.w;            \
  }
