#include "engine/nn/safetensors_values.h"

#include <bit>
#include <cmath>
#include <cstring>

#include "engine/util/error.h"

namespace uniplane::nn {

namespace {

[[noreturn]] void refuse(const SafeTensor& t, const std::string& source, const std::string& rule) {
  throw Error(source + ": tensor '" + t.name + "' (" + safetensors_dtype_name(t.dtype) + " " +
              shape_string(t.shape) + "): " + rule);
}

template <typename T>
T element(const SafeTensor& t, size_t i) {
  T v;
  std::memcpy(&v, t.data.data() + i * sizeof(T), sizeof(T));
  return v;
}

size_t count(const SafeTensor& t) {
  return t.data.size() / stored_type_size(t.dtype);
}

// An integer element as sign and magnitude, so every I64 and U64 value (up to 2^64 - 1) is held exactly.
struct Integer {
  bool negative;
  uint64_t magnitude;
  std::string text() const {
    std::string s = std::to_string(magnitude);
    if (negative) s.insert(s.begin(), '-');
    return s;
  }
};

template <typename T>
Integer integer_of(T v) {
  if constexpr (std::is_signed_v<T>) {
    if (v < 0) return {true, uint64_t(-(int64_t(v) + 1)) + 1};
  }
  return {false, uint64_t(v)};
}

bool is_integer(StoredType d) {
  return d != StoredType::f64 && d != StoredType::f32 && d != StoredType::f16 && d != StoredType::bf16;
}

// Calls f(i, Integer) for every element of an integer or BOOL tensor.
template <typename F>
void for_each_integer(const SafeTensor& t, const std::string& source, F&& f) {
  const size_t n = count(t);
  auto each = [&]<typename T>(T) {
    for (size_t i = 0; i < n; ++i) f(i, integer_of(element<T>(t, i)));
  };
  switch (t.dtype) {
    case StoredType::i64:
      return each(int64_t{});
    case StoredType::i32:
      return each(int32_t{});
    case StoredType::i16:
      return each(int16_t{});
    case StoredType::i8:
      return each(int8_t{});
    case StoredType::u64:
      return each(uint64_t{});
    case StoredType::u32:
      return each(uint32_t{});
    case StoredType::u16:
      return each(uint16_t{});
    case StoredType::u8:
      return each(uint8_t{});
    case StoredType::boolean:
      for (size_t i = 0; i < n; ++i) {
        const uint8_t b = element<uint8_t>(t, i);
        if (b > 1)
          refuse(
              t, source,
              "BOOL byte " + std::to_string(b) + " at element " + std::to_string(i) + " is neither 0 nor 1");
        f(i, Integer{false, b});
      }
      return;
    default:
      refuse(t, source, "not an integer dtype");
  }
}

// Whether float holds the integer exactly: the odd part must fit the 24-bit significand.
bool exact_in_f32(uint64_t magnitude) {
  if (magnitude == 0) return true;
  return (magnitude >> std::countr_zero(magnitude)) < (uint64_t(1) << 24);
}

}  // namespace

float f16_bits_to_float(uint16_t bits) {
  const uint32_t sign = uint32_t(bits >> 15) << 31, exponent = (bits >> 10) & 0x1f, mantissa = bits & 0x3ff;
  if (exponent == 0x1f)  // infinity or NaN; the NaN payload is kept
    return std::bit_cast<float>(sign | 0x7f800000u | (mantissa << 13));
  if (exponent != 0) return std::bit_cast<float>(sign | ((exponent + 112) << 23) | (mantissa << 13));
  // Zero or subnormal: mantissa * 2^-24, exact in float.
  const float magnitude = std::ldexp(float(mantissa), -24);
  return sign ? -magnitude : magnitude;
}

float bf16_bits_to_float(uint16_t bits) {
  return std::bit_cast<float>(uint32_t(bits) << 16);
}

std::vector<float> read_f32(const SafeTensor& t, const std::string& source, IntegerToF32 integers) {
  const size_t n = count(t);
  std::vector<float> out(n);
  switch (t.dtype) {
    case StoredType::f32:
      return t.values<float>();
    case StoredType::f16:
      for (size_t i = 0; i < n; ++i) out[i] = f16_bits_to_float(element<uint16_t>(t, i));
      return out;
    case StoredType::bf16:
      for (size_t i = 0; i < n; ++i) out[i] = bf16_bits_to_float(element<uint16_t>(t, i));
      return out;
    case StoredType::f64:
      for (size_t i = 0; i < n; ++i) {
        const double v = element<double>(t, i);
        out[i] = float(v);
        if (std::isfinite(v) && !std::isfinite(out[i]))
          refuse(t, source,
                 "F64 value " + std::to_string(v) + " at element " + std::to_string(i) +
                     " overflows F32 (F64 -> F32 needs every finite value within +-3.4028235e38)");
      }
      return out;
    default:
      break;
  }
  if (integers != IntegerToF32::exact)
    refuse(t, source,
           std::string("expected a floating-point dtype (F32, F16, BF16, F64), got ") +
               safetensors_dtype_name(t.dtype));
  for_each_integer(t, source, [&](size_t i, Integer v) {
    if (!exact_in_f32(v.magnitude))
      refuse(t, source,
             safetensors_dtype_name(t.dtype) + std::string(" value ") + v.text() + " at element " +
                 std::to_string(i) + " is not exactly representable in F32 (integers convert to " +
                 "F32 only when exact)");
    const float m = float(v.magnitude);
    out[i] = v.negative ? -m : m;
  });
  return out;
}

std::vector<int32_t> read_i32(const SafeTensor& t, const std::string& source) {
  if (t.dtype == StoredType::i32) return t.values<int32_t>();
  if (!is_integer(t.dtype))
    refuse(t, source,
           std::string("expected an integer dtype for I32, got ") + safetensors_dtype_name(t.dtype));
  std::vector<int32_t> out(count(t));
  for_each_integer(t, source, [&](size_t i, Integer v) {
    const uint64_t limit = v.negative ? uint64_t(1) << 31 : (uint64_t(1) << 31) - 1;
    if (v.magnitude > limit)
      refuse(t, source,
             safetensors_dtype_name(t.dtype) + std::string(" value ") + v.text() + " at element " +
                 std::to_string(i) + " does not fit I32 (" + safetensors_dtype_name(t.dtype) +
                 " -> I32 needs every value in [-2147483648, 2147483647])");
    out[i] = v.negative ? int32_t(-int64_t(v.magnitude)) : int32_t(v.magnitude);
  });
  return out;
}

}  // namespace uniplane::nn
