// Push constants shared by the fused attention kernels.
layout(push_constant) uniform Push {
  uint groups;      // 8-lane groups in the dispatch
  uint nq, nk, c4;  // queries, keys, C / 4
  uint heads, qblocks, words;  // ceil(Nq / 8), mask words per row
  uint chunk_keys, chunks;     // keys per chunk (a multiple of 8), ceil(Nk / chunk_keys)
  float scale;
  uint kblocks;  // ceil(Nk / 8)
} p;
