// Video in, planes out, one fragment at a time: each fragment runs through the pipeline (pipeline.h) with
// the tracker's queries, its decoder outputs become planes (host/planes/planes_from_masks.h), and those
// planes fold into the global plane map (host/tracking/plane_map.h), whose recently seen planes become the
// next fragment's track queries (TrackFormer, UniPlane §3.3). `uniplane detect` drives it; so will
// `reconstruct` and the library API.
//
// Frames: the map lives in the engine's z-up aligned world (the frame of FragmentInputs' poses); exports
// move it back to the user's world with Scene::alignment.world_from_input (see export_options()).
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include "host/io/scene.h"
#include "host/pipeline/pipeline.h"
#include "host/planes/planes_from_masks.h"
#include "host/tracking/plane_map.h"

namespace uniplane::pipeline {

struct DetectorOptions {
  host::PlanesFromMasksOptions planes;
  // voxel_size_m is taken from the fragment grids; grid_origin_m must be the fragment config's
  // grid_origin_m (the grid the volume origins are snapped to); the other fields are used as given.
  host::PlaneMapOptions map;
  bool tracking = true;  // feed the map's recent planes back as track queries (false: every fragment alone)
  uint64_t seed = 0;     // the decoder's key subset under its cap (varied per fragment from this)
  // RunOptions::on_stage_end, then "planes" once the fragment's planes are in the map.
  std::function<void(const char* stage)> on_stage_end;
};

// What one fragment gave, for progress lines and run reports.
struct FragmentDetection {
  int fragment = 0;
  int64_t voxels = 0;                               // finest-level voxels
  int64_t keys = 0;                                 // of them, the decoder's keys
  int64_t track_queries = 0;                        // fed in from the map
  int64_t planes = 0;                               // planes found in the fragment
  int64_t tracked = 0, geometric = 0, created = 0;  // how they entered the map
  StageTimings timings;
  double ms = 0;  // wall clock, pipeline and host work
};

// Host copies of one fragment's finest-level predictions and the decoder's last prediction, in the form
// planes_from_masks reads: positions in the aligned world (metres, in double from the integer coords),
// occupancy probabilities, per-voxel heads, plane probability = softmax(class logits)[plane], mask logits,
// output embeddings and, for the first in.track_queries rows, their map ids (`track_ids`).
host::MaskPlaneInput mask_plane_input(const FragmentInputs& in, const FragmentOutputs& out,
                                      const std::vector<int>& track_ids);

class PlaneDetector {
 public:
  // The model must be materialised (and loaded); it runs in eval mode.
  PlaneDetector(vk::Context& ctx, PipelineModel& model, const DetectorOptions& options = {});

  // Runs the fragment (fragment indices must increase; in.track_queries is set here) and updates the map.
  FragmentDetection add_fragment(int fragment_index, FragmentInputs in);

  const host::PlaneMap& map() const { return map_; }

 private:
  vk::Context& ctx_;
  PipelineModel& model_;
  DetectorOptions options_;
  host::PlaneMap map_;
  bool map_ready_ = false;
};

// Export settings that write the map in the user's own world frame (the inverse of the reader's alignment).
host::PlaneMapExportOptions export_options(const host::Scene& scene);

}  // namespace uniplane::pipeline
