#include "host/pipeline/plane_detector.h"

#include <Eigen/LU>

#include <chrono>
#include <cmath>

#include "engine/util/error.h"

namespace uniplane::pipeline {

namespace {

using Clock = std::chrono::steady_clock;

double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

// A distinct key seed per fragment, so successive fragments do not draw the same subset pattern.
uint64_t fragment_seed(uint64_t seed, int fragment) {
  return seed * 0x9E3779B97F4A7C15ull + uint64_t(fragment) + 1;
}

}  // namespace

host::MaskPlaneInput mask_plane_input(const FragmentInputs& in, const FragmentOutputs& out,
                                      const std::vector<int>& track_ids) {
  host::MaskPlaneInput m;
  m.voxel_size_m = in.grid.voxel_size;
  const int64_t n = out.coords.defined() ? out.coords.dim(0) : 0;
  if (n == 0 || out.decoder.predictions.empty()) return m;  // nothing occupied: no planes

  const std::vector<int32_t> coords = out.coords.download<int32_t>();
  m.positions.resize(size_t(n));
  for (int64_t i = 0; i < n; ++i)
    for (int a = 0; a < 3; ++a)
      m.positions[size_t(i)][a] = in.grid.origin[size_t(a)] + coords[size_t(4 * i + a)] * in.grid.voxel_size;
  m.occupancy = out.occupancy.download<float>();
  for (float& p : m.occupancy) p = float(sigmoid(p));
  m.normal = out.normal.download<float>();
  m.offset = out.offset.download<float>();
  m.center = out.center.download<float>();

  const decoder::DecoderPrediction& last = out.decoder.predictions.back();
  const std::vector<float> logits = last.class_logits.download<float>();
  const int64_t nq = last.class_logits.dim(0);
  m.plane_probability.resize(size_t(nq));
  for (int64_t q = 0; q < nq; ++q)  // softmax over (plane, no plane)
    m.plane_probability[size_t(q)] =
        float(sigmoid(double(logits[size_t(2 * q)]) - logits[size_t(2 * q + 1)]));
  m.mask_logits = last.mask_logits.download<float>();
  m.embedding_channels = out.decoder.queries.dim(1);
  m.embeddings = out.decoder.queries.download<float>();
  if (int64_t(track_ids.size()) != out.decoder.track_count)
    throw Error("mask_plane_input: " + std::to_string(track_ids.size()) + " track ids for " +
                std::to_string(out.decoder.track_count) + " track queries");
  m.track_ids.assign(size_t(nq), -1);
  for (size_t t = 0; t < track_ids.size(); ++t) m.track_ids[t] = track_ids[t];
  return m;
}

PlaneDetector::PlaneDetector(vk::Context& ctx, PipelineModel& model, const DetectorOptions& options)
    : ctx_(ctx), model_(model), options_(options), map_(options.map) {}

FragmentDetection PlaneDetector::add_fragment(int fragment_index, FragmentInputs in) {
  const auto t0 = Clock::now();
  if (!map_ready_) {  // the map's world grid is the fragments' (origins are snapped to it)
    host::PlaneMapOptions mo = options_.map;
    mo.voxel_size_m = in.grid.voxel_size;
    map_ = host::PlaneMap(mo);
    map_ready_ = true;
  }
  FragmentDetection d;
  d.fragment = fragment_index;

  // Track queries: the decoder embeddings of the planes the map saw recently, with their ids.
  std::vector<int> track_ids;
  if (options_.tracking) {
    const std::vector<host::TrackQuery> tracks = map_.track_queries();
    const int64_t hidden = model_.config().decoder.hidden;
    std::vector<float> rows;
    for (const host::TrackQuery& t : tracks) {
      if (int64_t(t.embedding.size()) != hidden)
        throw Error("plane detector: plane " + std::to_string(t.id) + " has a " +
                    std::to_string(t.embedding.size()) + "-wide embedding, the decoder's queries are " +
                    std::to_string(hidden) + " wide");
      track_ids.push_back(t.id);
      rows.insert(rows.end(), t.embedding.begin(), t.embedding.end());
    }
    if (!track_ids.empty())
      in.track_queries = Tensor::from(ctx_, {int64_t(track_ids.size()), hidden}, rows, "track_queries");
  }
  d.track_queries = int64_t(track_ids.size());

  RunOptions ro;
  ro.mode = PipelineMode::eval;
  ro.seed = fragment_seed(options_.seed, fragment_index);
  ro.timings = &d.timings;
  ro.on_stage_end = options_.on_stage_end;
  const FragmentOutputs out = run_fragment(ctx_, model_, in, ro);
  d.voxels = out.coords.defined() ? out.coords.dim(0) : 0;
  d.keys = int64_t(out.key_rows.size());

  const host::FragmentPlanes planes =
      host::planes_from_masks(mask_plane_input(in, out, track_ids), options_.planes);
  d.planes = int64_t(planes.planes.size());
  const host::PlaneMapUpdate update = map_.update(fragment_index, planes.planes);
  for (host::PlaneMatch m : update.match) {
    d.tracked += m == host::PlaneMatch::tracked;
    d.geometric += m == host::PlaneMatch::geometric;
    d.created += m == host::PlaneMatch::created;
  }
  if (options_.on_stage_end) options_.on_stage_end("planes");
  d.ms = std::chrono::duration<double>(Clock::now() - t0).count() * 1e3;
  return d;
}

host::PlaneMapExportOptions export_options(const host::Scene& scene) {
  host::PlaneMapExportOptions e;
  e.output_from_map = scene.alignment.world_from_input.inverse();
  return e;
}

}  // namespace uniplane::pipeline
