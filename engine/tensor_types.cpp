// The tensor helpers that need no device (names and sizes of dtypes and shapes), apart from tensor.cpp so
// that the file readers (safetensors) link without the Vulkan runtime: the fuzz targets and the host
// reader tests link uniplane_engine_io alone.
#include "engine/tensor.h"

namespace uniplane {

size_t dtype_size(DType t) {
  return t == DType::f16 ? 2 : 4;
}

const char* dtype_name(DType t) {
  switch (t) {
    case DType::f32:
      return "f32";
    case DType::f16:
      return "f16";
    case DType::i32:
      return "i32";
    case DType::u32:
      return "u32";
  }
  return "?";
}

std::string shape_string(const Shape& s) {
  std::string out;
  for (size_t i = 0; i < s.size(); ++i) {
    if (i) out.push_back('x');
    out.append(std::to_string(s[i]));
  }
  return out.empty() ? "scalar" : out;
}

int64_t shape_numel(const Shape& s) {
  int64_t n = 1;
  for (int64_t d : s) n *= d;
  return n;
}

}  // namespace uniplane
