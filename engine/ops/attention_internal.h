// Shared by the fused (attention.cpp) and unfused (attention_unfused.cpp) attention formulations: the
// checked shape and the mask's per-row "open" flags. Not part of the public API.
#pragma once

#include <cstdint>
#include <string>

#include "engine/ops/attention.h"
#include "engine/tensor.h"

namespace uniplane::ops::attention_detail {

inline constexpr const char* kOp = "attention";

struct Shape {
  int64_t nq = 0, nk = 0, c = 0, heads = 1, d = 0, words = 0;
  float scale = 0;
  bool masked = false;
  std::string text() const;  // "Nq 7 x Nk 45, 2 heads x 8" for errors and profiles
};

// Checks q, k, v, the mask and the options; `what` names the calling function.
Shape check_inputs(const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& mask,
                   const AttentionOptions& options, const std::string& what);
void require_shape(const Tensor& t, const uniplane::Shape& want, const std::string& what, const char* name);

// open (Nq) u32: 1 where the mask row has no bit below Nk set (the query attends every key).
Tensor open_rows(vk::Recorder& rec, const Tensor& mask, const Shape& s);

void unfused_forward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& mask,
                     const Tensor& out, const Tensor& lse, const Shape& s);
void unfused_backward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v,
                      const Tensor& mask, const Tensor& dout, const AttentionGrads& grads, const Shape& s);

}  // namespace uniplane::ops::attention_detail
