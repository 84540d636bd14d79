// Checked conversions from a safetensors tensor as stored (safetensors.h: any spec dtype) to the engine's
// element types, for readers of foreign exports (PyTorch state dicts hold I64 counters, F16 / BF16 / F64
// weights). Every conversion is explicit and either exact or a stated rounding; anything else throws Error
// naming the source file, the tensor, the element and the rule:
//   to F32  F32 as is; F16, BF16 exactly (subnormals, infinities and NaN included); F64 rounded to nearest,
//           refused where a finite value overflows F32. Integers and BOOL only where the caller asks
//           (IntegerToF32::exact, for counters such as num_batches_tracked), and only values F32 holds
//           exactly (every |v| <= 2^24, larger ones when their odd part fits 24 bits).
//   to I32  I32 as is; I64, U64, U32, I16, I8, U16, U8, BOOL when every value lies in [-2^31, 2^31 - 1];
//           floating-point tensors are refused (no silent truncation).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "engine/nn/safetensors.h"

namespace uniplane::nn {

enum class IntegerToF32 { refuse, exact };

std::vector<float> read_f32(const SafeTensor& t, const std::string& source,
                            IntegerToF32 integers = IntegerToF32::refuse);
std::vector<int32_t> read_i32(const SafeTensor& t, const std::string& source);

// IEEE binary16 / bfloat16 bits to the float they denote (exact for every input).
float f16_bits_to_float(uint16_t bits);
float bf16_bits_to_float(uint16_t bits);

}  // namespace uniplane::nn
