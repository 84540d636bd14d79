// The loop of a batch run over one shard: one result folder per scene, resumable. A scene is done when
// OUT/NAME exists: its files are written into OUT/.partial-NAME, which is renamed to OUT/NAME only once
// complete, so a crash leaves no half-written OUT/NAME (the next run deletes the stale .partial-NAME and
// starts that scene again). A scene that fails is reported and the shard goes on with the next.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "host/batch/batch_manifest.h"

namespace uniplane::host {

enum class BatchStatus { done, skipped, failed };

struct BatchRow {
  std::string name;
  size_t position = 0;  // in the manifest
  BatchStatus status = BatchStatus::done;
  std::string error;  // failed: what went wrong
  size_t frames = 0, fragments = 0, planes = 0;
  double seconds = 0;
  uint64_t peak_used_bytes = 0, peak_reserved_bytes = 0;  // device memory over the scene (0: unknown)
};

// Runs one scene, writing every file into `partial_dir` (which exists and is empty), and returns its row
// (name, position and status are filled in by run_batch). Throws on failure.
using BatchSceneRunner = std::function<BatchRow(const BatchScene& scene, const std::string& partial_dir)>;

std::string result_dir(const std::string& out_dir, const std::string& name);   // OUT/NAME
std::string partial_dir(const std::string& out_dir, const std::string& name);  // OUT/.partial-NAME

// The scenes of `shard` in manifest order: skipped when OUT/NAME exists, else run through `run` and
// renamed into place. `log` gets one line per scene as it starts and ends.
std::vector<BatchRow> run_batch(const BatchManifest& manifest, const Shard& shard, const std::string& out_dir,
                                const BatchSceneRunner& run,
                                const std::function<void(const std::string&)>& log);

// One row per scene: name, status, frames, fragments, planes, seconds, peak device memory (MiB).
std::string format_batch_table(const std::vector<BatchRow>& rows);
// The same as tab-separated values with a header line.
std::string batch_table_tsv(const std::vector<BatchRow>& rows);
// "shard-I-of-N" (the shard's own summary files never clash with another shard's).
std::string shard_tag(const Shard& s);

}  // namespace uniplane::host
