// Small helpers shared by op wrappers.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "engine/tensor.h"
#include "engine/util/error.h"

namespace uniplane::ops {

constexpr uint32_t kLocal1D = 256;  // multiple of every subgroup size seen (8..64)

inline uint32_t div_up(uint64_t a, uint64_t b) {
  return uint32_t((a + b - 1) / b);
}
inline std::array<uint32_t, 3> grid_1d(uint64_t n, uint32_t local = kLocal1D) {
  return {std::max<uint32_t>(div_up(n, local), 1), 1, 1};
}

inline void require(bool ok, const std::string& op, const std::string& why) {
  if (!ok) throw Error(op + ": " + why);
}

inline void require_dtype(const Tensor& t, DType d, const std::string& op) {
  require(t.dtype() == d, op,
          "tensor '" + t.name() + "' is " + dtype_name(t.dtype()) + ", expected " + dtype_name(d));
}

inline uint32_t checked_u32(int64_t v, const std::string& op, const char* what) {
  require(v >= 0 && v <= int64_t(UINT32_MAX), op, std::string(what) + " does not fit 32 bits");
  return uint32_t(v);
}

}  // namespace uniplane::ops
