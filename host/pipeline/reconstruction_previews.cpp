#include "host/pipeline/reconstruction_previews.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/util/error.h"
#include "host/gt/plane_overlay.h"
#include "host/gt/plane_render.h"
#include "host/planes/plane_transform.h"

namespace uniplane::pipeline {

std::vector<size_t> preview_keyframes(const ScenePlan& plan, const SceneReconstruction& r, int count) {
  std::vector<size_t> frames;
  for (const FragmentReport& f : r.fragments) {
    const auto& fr = plan.plan.fragments.at(size_t(f.fragment)).frames;
    frames.insert(frames.end(), fr.begin(), fr.end());
  }
  std::sort(frames.begin(), frames.end());
  frames.erase(std::unique(frames.begin(), frames.end()), frames.end());
  if (count <= 0 || frames.empty()) return {};
  if (size_t(count) >= frames.size()) return frames;
  std::vector<size_t> out;
  for (int i = 0; i < count; ++i) {
    const size_t k =
        count == 1 ? 0 : size_t(std::lround(double(i) * double(frames.size() - 1) / (count - 1)));
    if (out.empty() || out.back() != frames[k]) out.push_back(frames[k]);
  }
  return out;
}

PreviewFiles write_reconstruction_previews(const std::string& dir, const ScenePlan& plan,
                                           const SceneReconstruction& r, const PreviewOptions& o) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (!fs::is_directory(dir)) throw Error(dir + ": cannot create the preview folder (" + ec.message() + ")");
  PreviewFiles files;
  if (!r.planes.planes.empty()) {
    // The plan view looks straight down the engine's z-up world.
    host::PlaneRenderOptions view;
    view.width = o.plan_width;
    view.height = o.plan_height;
    view.view_direction = Eigen::Vector3d(0, 0, -1);
    view.fov_deg = 30;
    files.plan = (fs::path(dir) / "plan.png").string();
    host::render_planes_png(files.plan, host::transform_plane_set(r.planes, r.world_from_input), view);
  }
  // The planes are in the input frame, the scene's poses in the aligned one.
  const Eigen::Matrix4d input_from_world = r.world_from_input.inverse();
  for (size_t i : preview_keyframes(plan, r, o.keyframes)) {
    const host::Frame& frame = plan.scene.frames.at(i);
    const host::PlaneOverlay overlay =
        host::overlay_planes(plan.scene.load_color(i), r.planes, frame.K, input_from_world * frame.pose);
    files.overlays.push_back((fs::path(dir) / ("keyframe_" + frame.id + ".png")).string());
    host::write_rgb_png(files.overlays.back(), overlay.rgb);
  }
  return files;
}

}  // namespace uniplane::pipeline
