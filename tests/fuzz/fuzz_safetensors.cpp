// safetensors files (engine/nn/safetensors.h) and the checked conversions of their tensors to the
// engine's F32 / I32 (engine/nn/safetensors_values.h), as checkpoints and weight imports read them.
#include "engine/nn/safetensors.h"
#include "engine/nn/safetensors_values.h"
#include "tests/fuzz/fuzz_support.h"

using uniplane::fuzz::refused_or_ok;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace nn = uniplane::nn;
  const std::string source = "fuzz-input.safetensors";
  nn::SafeTensorsFile file;
  try {
    file = nn::decode_safetensors(uniplane::fuzz::as_text(data, size), source);
  } catch (const uniplane::Error& e) {
    uniplane::fuzz::require_names(e, source);
    return 0;
  }
  for (const nn::SafeTensor& t : file.tensors) {
    refused_or_ok(source, [&] { nn::read_f32(t, source); });
    refused_or_ok(source, [&] { nn::read_f32(t, source, nn::IntegerToF32::exact); });
    refused_or_ok(source, [&] { nn::read_i32(t, source); });
  }
  // What was read writes back (unless the writer refuses its names, e.g. an empty one) and reads again
  // to the same tensors.
  std::string bytes;
  try {
    bytes = nn::encode_safetensors(file);
  } catch (const uniplane::Error&) {
    return 0;
  }
  const nn::SafeTensorsFile again = nn::decode_safetensors(bytes, source);
  if (again.tensors.size() != file.tensors.size()) __builtin_trap();
  for (const nn::SafeTensor& t : file.tensors) {
    const nn::SafeTensor* u = again.find(t.name);
    if (!u || u->dtype != t.dtype || u->shape != t.shape || u->data != t.data) __builtin_trap();
  }
  return 0;
}
