#include "host/batch/batch_run.h"

#include <chrono>
#include <cstdio>
#include <exception>
#include <filesystem>

namespace uniplane::host {

namespace {

namespace fs = std::filesystem;

const char* status_name(BatchStatus s) {
  switch (s) {
    case BatchStatus::done:
      return "done";
    case BatchStatus::skipped:
      return "skipped (done before)";
    case BatchStatus::failed:
      return "FAILED";
  }
  return "?";
}

std::string mib(uint64_t bytes) {
  if (bytes == 0) return "-";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", double(bytes) / double(1 << 20));
  return b;
}

}  // namespace

std::string result_dir(const std::string& out_dir, const std::string& name) {
  return (fs::path(out_dir) / name).string();
}

std::string partial_dir(const std::string& out_dir, const std::string& name) {
  return (fs::path(out_dir) / (".partial-" + name)).string();
}

std::string shard_tag(const Shard& s) {
  return "shard-" + std::to_string(s.index) + "-of-" + std::to_string(s.count);
}

std::vector<BatchRow> run_batch(const BatchManifest& manifest, const Shard& shard, const std::string& out_dir,
                                const BatchSceneRunner& run,
                                const std::function<void(const std::string&)>& log) {
  fs::create_directories(out_dir);
  const std::vector<size_t> mine = shard_scenes(manifest.scenes.size(), shard);
  std::vector<BatchRow> rows;
  for (size_t k = 0; k < mine.size(); ++k) {
    const BatchScene& scene = manifest.scenes[mine[k]];
    std::string head = "[";  // built by appends: GCC 12 misreads "literal" + string here (-Wrestrict)
    head.append(std::to_string(k + 1)).append("/").append(std::to_string(mine.size())).append("] ");
    head.append(scene.name);
    const std::string final_dir = result_dir(out_dir, scene.name), partial = partial_dir(out_dir, scene.name);
    BatchRow row;
    if (fs::exists(final_dir)) {
      row.status = BatchStatus::skipped;
      log(head + ": " + final_dir + " exists, skipped");
    } else {
      log(head + ": " + scene.scene_dir + " -> " + final_dir);
      fs::remove_all(partial);  // a crashed earlier run's leftovers
      fs::create_directories(partial);
      const auto t0 = std::chrono::steady_clock::now();
      try {
        row = run(scene, partial);
        fs::rename(partial, final_dir);
        row.status = BatchStatus::done;
      } catch (const std::exception& e) {
        std::error_code ec;
        fs::remove_all(partial, ec);
        row.status = BatchStatus::failed;
        row.error = e.what();
        log(head + ": FAILED: " + row.error);
      }
      row.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    }
    row.name = scene.name;
    row.position = mine[k];
    rows.push_back(std::move(row));
  }
  return rows;
}

std::string format_batch_table(const std::vector<BatchRow>& rows) {
  std::string out;
  char line[512];
  std::snprintf(line, sizeof line, "%-24s %-22s %7s %9s %7s %9s %10s %10s\n", "scene", "status", "frames",
                "fragments", "planes", "seconds", "peak MiB", "held MiB");
  out += line;
  for (const BatchRow& r : rows) {
    const bool ran = r.status == BatchStatus::done;
    std::snprintf(line, sizeof line, "%-24s %-22s %7s %9s %7s %9s %10s %10s\n", r.name.c_str(),
                  status_name(r.status), ran ? std::to_string(r.frames).c_str() : "-",
                  ran ? std::to_string(r.fragments).c_str() : "-",
                  ran ? std::to_string(r.planes).c_str() : "-",
                  ran ? (std::to_string(int(r.seconds + 0.5))).c_str() : "-",
                  ran ? mib(r.peak_used_bytes).c_str() : "-", ran ? mib(r.peak_reserved_bytes).c_str() : "-");
    out += line;
    if (r.status == BatchStatus::failed) out += "    " + r.error + "\n";
  }
  return out;
}

std::string batch_table_tsv(const std::vector<BatchRow>& rows) {
  std::string out =
      "scene\tposition\tstatus\tframes\tfragments\tplanes\tseconds\tpeak_used_bytes\tpeak_reserved_"
      "bytes\terror\n";
  for (const BatchRow& r : rows) {
    std::string error = r.error;
    for (char& c : error)
      if (c == '\t' || c == '\n') c = ' ';
    out += r.name + "\t" + std::to_string(r.position) + "\t" +
           (r.status == BatchStatus::done      ? "done"
            : r.status == BatchStatus::skipped ? "skipped"
                                               : "failed") +
           "\t" + std::to_string(r.frames) + "\t" + std::to_string(r.fragments) + "\t" +
           std::to_string(r.planes) + "\t" + std::to_string(r.seconds) + "\t" +
           std::to_string(r.peak_used_bytes) + "\t" + std::to_string(r.peak_reserved_bytes) + "\t" + error +
           "\n";
  }
  return out;
}

}  // namespace uniplane::host
