// Shared helpers for benchmarks.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "engine/vk/context.h"

namespace uniplane::bench {

double median(std::vector<double> v);

// printf-style formatting of one number (e.g. fmt("%8.2f", ms)).
std::string fmt(const char* format, double v);

// Largest |got - want| over the largest |want| (infinite when the sizes differ).
double max_rel_err(const std::vector<float>& got, const std::vector<float>& want);

struct ProfiledTiming {
  double wall_ms = 0, gpu_ms = 0, flops = 0, bytes = 0;
  std::vector<std::pair<std::string, double>> last;  // the last repeat's dispatches: name, ms
};
// Median wall time and median summed device time of `run` (which records and submits itself, on a context
// with the profiler on), with the FLOPs and bytes its dispatches declared; one untimed warm-up run first.
ProfiledTiming time_profiled(vk::Context& ctx, int repeats, const std::function<void()>& run);

}  // namespace uniplane::bench
