#include "engine/vk/profiler.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/util/error.h"
#include "engine/vk/context.h"

namespace uniplane::vk {

Profiler::Profiler(Context& ctx) : device_name_(ctx.caps().name) {}

void Profiler::add(std::vector<ProfiledDispatch> d) {
  std::lock_guard<std::mutex> lock(mutex_);
  events_.insert(events_.end(), std::make_move_iterator(d.begin()), std::make_move_iterator(d.end()));
}

std::vector<ProfiledDispatch> Profiler::events() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return events_;
}

void Profiler::clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  events_.clear();
  regions_.clear();
}

size_t Profiler::event_count() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return events_.size();
}

void Profiler::add_region(ProfiledRegion region) {
  std::lock_guard<std::mutex> lock(mutex_);
  regions_.push_back(std::move(region));
}

std::vector<ProfiledRegion> Profiler::regions() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return regions_;
}

double Profiler::total_ms() const {
  std::lock_guard<std::mutex> lock(mutex_);
  double t = 0;
  for (const auto& e : events_) t += e.ms();
  return t;
}

std::vector<ProfileRow> Profiler::table(ProfileGroup by) const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::map<std::string, ProfileRow> rows;
  for (const auto& e : events_) {
    const std::string& key = by == ProfileGroup::shader && !e.shader.empty() ? e.shader : e.name;
    ProfileRow& r = rows[key];
    r.name = key;
    ++r.calls;
    r.total_ms += e.ms();
    r.flops += e.flops;
    r.bytes += e.bytes;
    r.flops_known = r.flops_known && e.flops > 0;
    r.bytes_known = r.bytes_known && e.bytes > 0;
  }
  std::vector<ProfileRow> out;
  for (auto& [k, r] : rows) out.push_back(r);
  std::sort(out.begin(), out.end(),
            [](const ProfileRow& a, const ProfileRow& b) { return a.total_ms > b.total_ms; });
  return out;
}

std::string Profiler::format_table(ProfileGroup by) const {
  const auto rows = table(by);
  double total = 0;
  for (const auto& r : rows) total += r.total_ms;
  std::ostringstream o;
  char line[256];
  const int width = by == ProfileGroup::shader ? 40 : 28;
  std::snprintf(line, sizeof line, "%-*s %7s %11s %6s %11s %10s %9s\n", width,
                by == ProfileGroup::shader ? "shader" : "op", "calls", "total ms", "%", "mean us", "GFLOP/s",
                "GB/s");
  o << line;
  auto rate = [](bool known, double v) {
    char b[32];
    if (known)
      std::snprintf(b, sizeof b, "%.2f", v);
    else
      std::snprintf(b, sizeof b, "-");
    return std::string(b);
  };
  for (const auto& r : rows) {
    std::snprintf(line, sizeof line, "%-*s %7llu %11.3f %6.1f %11.1f %10s %9s\n", width, r.name.c_str(),
                  static_cast<unsigned long long>(r.calls), r.total_ms,
                  total > 0 ? 100 * r.total_ms / total : 0, r.mean_us(),
                  rate(r.flops_known, r.gflops()).c_str(), rate(r.bytes_known, r.gbps()).c_str());
    o << line;
  }
  std::snprintf(line, sizeof line, "%-*s %7s %11.3f\n", width, "total", "", total);
  o << line;
  return o.str();
}

void Profiler::write_chrome_trace(const std::string& path) const {
  const auto evs = events();
  const auto regs = regions();
  double origin = evs.empty() ? 0 : evs.front().begin_ns;
  for (const auto& e : evs) origin = std::min(origin, e.begin_ns);
  nlohmann::json trace = nlohmann::json::array();
  trace.push_back({{"name", "process_name"}, {"ph", "M"}, {"pid", 1}, {"args", {{"name", device_name_}}}});
  trace.push_back(
      {{"name", "thread_name"}, {"ph", "M"}, {"pid", 1}, {"tid", 1}, {"args", {{"name", "compute queue"}}}});
  for (const auto& e : evs) {
    nlohmann::json args = {{"shape", e.shape}, {"shader", e.shader}, {"submission", e.submission}};
    if (e.flops > 0) args["GFLOP/s"] = e.ms() > 0 ? e.flops / (e.ms() * 1e6) : 0.0;
    if (e.bytes > 0) args["GB/s"] = e.ms() > 0 ? e.bytes / (e.ms() * 1e6) : 0.0;
    args["flops"] = e.flops;
    args["bytes"] = e.bytes;
    trace.push_back({{"name", e.name},
                     {"cat", "dispatch"},
                     {"ph", "X"},
                     {"pid", 1},
                     {"tid", 1},
                     {"ts", (e.begin_ns - origin) * 1e-3},
                     {"dur", (e.end_ns - e.begin_ns) * 1e-3},
                     {"args", args}});
  }
  if (!regs.empty())
    trace.push_back(
        {{"name", "thread_name"}, {"ph", "M"}, {"pid", 1}, {"tid", 2}, {"args", {{"name", "stages"}}}});
  for (const ProfiledRegion& r : regs) {
    if (r.first >= r.end || r.end > evs.size()) continue;  // no dispatch of its own
    double begin = evs[r.first].begin_ns, end = evs[r.first].end_ns;
    for (size_t i = r.first; i < r.end; ++i) {
      begin = std::min(begin, evs[i].begin_ns);
      end = std::max(end, evs[i].end_ns);
    }
    trace.push_back({{"name", r.name},
                     {"cat", "stage"},
                     {"ph", "X"},
                     {"pid", 1},
                     {"tid", 2},
                     {"ts", (begin - origin) * 1e-3},
                     {"dur", (end - begin) * 1e-3},
                     {"args",
                      {{"dispatches", r.end - r.first},
                       {"peak_used_MiB", double(r.peak_used_bytes) / (1 << 20)},
                       {"peak_reserved_MiB", double(r.peak_reserved_bytes) / (1 << 20)}}}});
  }
  const nlohmann::json doc = {{"traceEvents", trace}, {"displayTimeUnit", "ms"}};
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) throw Error("cannot write the profile " + path + ": unable to create " + tmp);
    out << doc.dump(1) << "\n";
    if (!out) throw Error("cannot write the profile " + path + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

}  // namespace uniplane::vk
