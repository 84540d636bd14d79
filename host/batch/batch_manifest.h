// The scenes of a batch run (`uniplane batch`) and how they are split over the shards of a scheduler
// (Slurm job arrays, Kubernetes indexed jobs).
//
// Manifest: one scene per line, "NAME SCENE_DIR [GT_DIR]"; '#' starts a comment; blank lines are skipped;
// relative paths are taken from the manifest's folder. NAME is the result folder's name: letters, digits,
// '_', '-' and '.', not starting with '.' (the run's own .partial-NAME folders start with one).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace uniplane::host {

struct BatchScene {
  std::string name;
  std::string scene_dir;
  std::string gt_dir;  // empty: no ground truth for this scene
  int line = 0;        // in the manifest
};

struct BatchManifest {
  std::string path;
  std::vector<BatchScene> scenes;  // in manifest order
};

// Throws Error naming the file and line for a line with the wrong number of fields, a bad or duplicate
// NAME, or a SCENE_DIR / GT_DIR that is not a folder; and for a missing or empty manifest.
BatchManifest read_batch_manifest(const std::string& path);

struct Shard {
  size_t index = 0, count = 1;
};

// "i/n" with 0 <= i < n (Slurm: $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT; Kubernetes:
// $JOB_COMPLETION_INDEX/<completions>). Throws Error naming the text otherwise.
Shard parse_shard(const std::string& text);

// The manifest positions shard `s` runs: j with j mod n == i, in manifest order. Stable: a scene's shard
// depends only on its position, so every shard of one manifest agrees without talking to the others.
std::vector<size_t> shard_scenes(size_t scene_count, const Shard& s);

}  // namespace uniplane::host
