#include "host/training/validation.h"

#include <chrono>
#include <filesystem>

#include "engine/util/error.h"
#include "host/gt/plane_outputs.h"
#include "host/pipeline/scene_reconstruction.h"

namespace uniplane::host::training {

ValidationResult validate_model(vk::Context& ctx, pipeline::PipelineModel& model,
                                const std::vector<std::string>& scene_dirs, const std::string& out_dir,
                                uint64_t seed) {
  ValidationResult r;
  int with_segmentation = 0;
  for (const std::string& dir : scene_dirs) {
    const auto t0 = std::chrono::steady_clock::now();
    ValidationScene v;
    v.name = std::filesystem::path(dir).filename().string();
    pipeline::ReconstructOptions o;
    o.fragments = model.config().fragments;
    o.seed = seed;
    const PlaneSet set = pipeline::reconstruct_scene(ctx, model, dir, o).planes;
    v.planes = int(set.planes.size());
    const std::string pred = (std::filesystem::path(out_dir) / v.name).string();
    write_plane_outputs(pred, set, PlyMesh{});
    if (set.planes.empty()) {
      // Nothing predicted: every GT point is missed (F = 0) rather than an error from an empty mesh.
      v.eval.name = v.name;
      v.eval.notes.push_back("no planes predicted");
      v.eval.geometry.acc = v.eval.geometry.comp = v.eval.geometry.chamfer = 1.0;
    } else {
      v.eval = evaluate_scene({v.name, pred, dir}, GeometryOptions{});
    }
    v.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    GeometryMetrics& g = r.geometry;
    g.acc += v.eval.geometry.acc;
    g.comp += v.eval.geometry.comp;
    g.prec += v.eval.geometry.prec;
    g.recall += v.eval.geometry.recall;
    g.fscore += v.eval.geometry.fscore;
    g.chamfer += v.eval.geometry.chamfer;
    if (v.eval.segmentation) {
      ++with_segmentation;
      r.segmentation.voi += v.eval.segmentation->voi;
      r.segmentation.ri += v.eval.segmentation->ri;
      r.segmentation.sc += v.eval.segmentation->sc;
    }
    r.scenes.push_back(std::move(v));
  }
  const double n = double(std::max<size_t>(1, r.scenes.size()));
  r.geometry.acc /= n;
  r.geometry.comp /= n;
  r.geometry.prec /= n;
  r.geometry.recall /= n;
  r.geometry.fscore /= n;
  r.geometry.chamfer /= n;
  if (with_segmentation > 0) {
    r.segmentation.voi /= with_segmentation;
    r.segmentation.ri /= with_segmentation;
    r.segmentation.sc /= with_segmentation;
  }
  return r;
}

}  // namespace uniplane::host::training
