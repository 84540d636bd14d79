// ops::sine_encoding_3d in the op harness against the double reference for N in {1, 37, 301} and C in
// {6, 66, 96}, points up to 25% of the box beyond either side, an anisotropic box and a non-default
// temperature; tolerance 2e-5 absolute (the arguments are at most a few times 2 pi, where float sin / cos
// and the float normalisation are good to a few 1e-6). FLOPs 8 per output, bytes 4 per output and 12
// per point.
#include <string>

#include "engine/ops/positional_encoding.h"
#include "tests/ops/families.h"
#include "tests/reference/positional_encoding.h"

namespace uniplane::test {

namespace {

OpCase encoding_case(int64_t n, int64_t channels, float temperature, uint64_t seed) {
  ops::SineEncoding3dOptions o;
  o.origin = {-1.5f, 0.25f, 2.0f};
  o.extent = {3.84f, 2.0f, 0.96f};
  o.temperature = temperature;
  OpCase c;
  c.name = std::to_string(n) + "x" + std::to_string(channels);
  c.name += "_T" + std::to_string(int(temperature));
  c.inputs = {{"points", {n, 3}, -0.25, 1.25}};
  c.seed = seed;
  c.prepare = [o](std::vector<std::vector<float>>& x) {  // u in [-0.25, 1.25) to world positions
    for (size_t i = 0; i < x[0].size(); ++i) x[0][i] = o.origin[i % 3] + o.extent[i % 3] * x[0][i];
  };
  c.forward = [o, channels](vk::Recorder& rec, nn::Tape*, const std::vector<Tensor>& x) {
    const Tensor out = Tensor::empty(x[0].context(), {x[0].dim(0), channels}, DType::f32, "encoding");
    ops::sine_encoding_3d(rec, x[0], o, out);
    return std::vector<Tensor>{out};
  };
  c.reference = [o, channels](const HostInputs& x) {
    return std::vector<std::vector<double>>{
        ref::sine_encoding_3d(x[0], channels, {o.origin[0], o.origin[1], o.origin[2]},
                              {o.extent[0], o.extent[1], o.extent[2]}, o.temperature)};
  };
  c.forward_tol = {2e-5, 0};
  c.flops = 8.0 * double(n * channels);
  c.bytes = 4.0 * double(n * channels) + 12.0 * double(n);
  return c;
}

std::vector<OpCase> test_cases() {
  std::vector<OpCase> out;
  uint64_t seed = 31;
  for (const float temperature : {10000.0f, 20.0f})
    for (const int64_t n : {1, 37, 301})
      for (const int64_t c : {6, 66, 96}) out.push_back(encoding_case(n, c, temperature, seed++));
  return out;
}

std::vector<OpCase> bench_cases() {
  return {encoding_case(65536, 96, 10000.0f, 1), encoding_case(65536, 384, 10000.0f, 2)};
}

}  // namespace

OpFamily positional_encoding_family() {
  return {"positional_encoding", test_cases, bench_cases};
}

}  // namespace uniplane::test
