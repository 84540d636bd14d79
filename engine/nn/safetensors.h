// The safetensors format (https://github.com/huggingface/safetensors), read and written on the host:
//   8 bytes   N, the header length, unsigned little-endian
//   N bytes   a UTF-8 JSON object: name -> {"dtype": "F32", "shape": [..], "data_offsets": [begin, end]},
//             dtype one of F64 F32 F16 BF16 I64 I32 I16 I8 U64 U32 U16 U8 BOOL (the spec's F8_* types are
//             refused by name),
//             plus an optional "__metadata__": {string: string}; padded with spaces to a multiple of 8
//   the data  little-endian, C order; offsets are relative to the data's start, and the tensors tile it
//             exactly (no gaps, no overlaps), as the reference reader requires.
// Writes are atomic (a temporary file beside the target, renamed into place). Reads check every rule
// and throw Error naming the file and the rule broken. A SafeTensor holds the file's bytes as stored;
// safetensors_values.h converts them, checked, to the engine's F32 / I32.
#pragma once

#include <cstdint>
#include <cstring>
#include <map>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

#include "engine/tensor.h"

namespace uniplane::nn {

// The element types a safetensors file may hold (wider than the engine's DType: PyTorch exports hold I64
// counters, F16 / BF16 / F64 weights, BOOL masks).
enum class StoredType { f64, f32, f16, bf16, i64, i32, i16, i8, u64, u32, u16, u8, boolean };

size_t stored_type_size(StoredType t);
const char* safetensors_dtype_name(StoredType t);  // the spec's name: "F64", "BF16", "BOOL", ...
StoredType stored_type_of(DType t);                // f32 -> F32, f16 -> F16 (raw half bits), i32, u32

// The stored type whose elements are a T (no F16 / BF16 / BOOL: those have no C++ element type here).
template <typename T>
constexpr StoredType stored_type_of() {
  if constexpr (std::is_same_v<T, double>)
    return StoredType::f64;
  else if constexpr (std::is_same_v<T, float>)
    return StoredType::f32;
  else if constexpr (std::is_same_v<T, int64_t>)
    return StoredType::i64;
  else if constexpr (std::is_same_v<T, int32_t>)
    return StoredType::i32;
  else if constexpr (std::is_same_v<T, int16_t>)
    return StoredType::i16;
  else if constexpr (std::is_same_v<T, int8_t>)
    return StoredType::i8;
  else if constexpr (std::is_same_v<T, uint64_t>)
    return StoredType::u64;
  else if constexpr (std::is_same_v<T, uint32_t>)
    return StoredType::u32;
  else if constexpr (std::is_same_v<T, uint16_t>)
    return StoredType::u16;
  else if constexpr (std::is_same_v<T, uint8_t>)
    return StoredType::u8;
  else
    static_assert(sizeof(T) == 0, "no safetensors dtype for this type");
}

struct SafeTensor {
  std::string name;
  StoredType dtype = StoredType::f32;
  Shape shape;
  std::vector<uint8_t> data;  // little-endian bytes, numel * stored_type_size

  template <typename T>
  std::vector<T> values() const;  // the raw elements; the dtype must be exactly T's (no conversion)
};

struct SafeTensorsFile {
  std::vector<SafeTensor> tensors;  // in data order
  std::map<std::string, std::string> metadata;

  const SafeTensor* find(const std::string& name) const;  // null if absent
  // Appends a tensor of numel(shape) elements of `dtype`, copied from `data` (raw little-endian bytes).
  void add(std::string name, StoredType dtype, Shape shape, const void* data);
  void add(std::string name, DType dtype, Shape shape, const void* data) {
    add(std::move(name), stored_type_of(dtype), std::move(shape), data);
  }
};

// The file's bytes; tensors are laid out in the given order. `source` names the data in errors.
std::string encode_safetensors(const SafeTensorsFile& file);
SafeTensorsFile decode_safetensors(std::string_view bytes, const std::string& source);

void save_safetensors(const std::string& path, const SafeTensorsFile& file);  // atomic
SafeTensorsFile load_safetensors(const std::string& path);

// Writes `bytes` to `path` through a temporary file and a rename; throws Error naming the path.
void write_bytes_atomically(const std::string& path, std::string_view bytes);

template <typename T>
std::vector<T> SafeTensor::values() const {
  if (dtype != stored_type_of<T>())
    throw Error("safetensors: tensor '" + name + "' is " + safetensors_dtype_name(dtype) + ", read as " +
                safetensors_dtype_name(stored_type_of<T>()));
  std::vector<T> out(data.size() / sizeof(T));
  std::memcpy(out.data(), data.data(), out.size() * sizeof(T));  // the host is little-endian (static_assert)
  return out;
}

}  // namespace uniplane::nn
