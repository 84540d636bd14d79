// GPU-side profiling (off by default, ContextOptions::profile): a timestamp pair around every
// dispatch, labelled with the op's name and shape; a per-shader table with GFLOP/s and GB/s from the
// FLOPs and bytes each op declares; Chrome-trace JSON (chrome://tracing, ui.perfetto.dev).
//
// While profiling, the recorder serialises dispatches (a barrier before each), so each pair measures one
// op alone rather than overlapped work.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

namespace uniplane::vk {

class Context;

struct ProfiledDispatch {
  std::string name;   // op name, e.g. "gemm"
  std::string shape;  // e.g. "1024x1024x1024 nn"
  std::string shader;
  double flops = 0, bytes = 0;
  double begin_ns = 0, end_ns = 0;  // device time, relative to an arbitrary origin
  uint64_t submission = 0;
  double ms() const { return (end_ns - begin_ns) * 1e-6; }
};

struct ProfileRow {
  std::string name;
  uint64_t calls = 0;
  double total_ms = 0, flops = 0, bytes = 0;
  bool flops_known = true, bytes_known = true;  // every call declared them (else the table shows '-')
  double mean_us() const { return calls ? total_ms * 1e3 / double(calls) : 0; }
  double gflops() const { return total_ms > 0 ? flops / (total_ms * 1e6) : 0; }
  double gbps() const { return total_ms > 0 ? bytes / (total_ms * 1e6) : 0; }
};

// Rows of the table: one per op name, or one per shader (the SPIR-V the dispatches ran).
enum class ProfileGroup { op, shader };

// A named span of the run (a pipeline stage of one fragment): the dispatches events()[first, end) and the
// peak device memory while it ran. Drawn as its own track in the Chrome trace.
struct ProfiledRegion {
  std::string name;
  size_t first = 0, end = 0;
  uint64_t peak_used_bytes = 0, peak_reserved_bytes = 0;
};

class Profiler {
 public:
  explicit Profiler(Context& ctx);

  void add(std::vector<ProfiledDispatch> dispatches);
  std::vector<ProfiledDispatch> events() const;
  // Sorted by total time. GFLOP/s and GB/s print as '-' for rows with a call that declared no FLOPs
  // (or bytes): unknown, not zero.
  std::vector<ProfileRow> table(ProfileGroup by = ProfileGroup::op) const;
  std::string format_table(ProfileGroup by = ProfileGroup::op) const;
  size_t event_count() const;
  void add_region(ProfiledRegion region);
  std::vector<ProfiledRegion> regions() const;
  double total_ms() const;
  void clear();
  // Writes {"traceEvents": [...]} atomically (temp file + rename).
  void write_chrome_trace(const std::string& path) const;
  uint64_t next_submission() { return ++submissions_; }

 private:
  mutable std::mutex mutex_;
  std::vector<ProfiledDispatch> events_;
  std::vector<ProfiledRegion> regions_;
  uint64_t submissions_ = 0;
  std::string device_name_;
};

}  // namespace uniplane::vk
