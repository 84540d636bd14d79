#include "host/io/scene_reader.h"

#include <filesystem>

#include "engine/util/error.h"
#include "host/io/camera_files.h"
#include "host/io/frame_files.h"
#include "host/io/image_files.h"
#include "host/io/layout_readers.h"
#include "host/io/world_alignment.h"

namespace uniplane::host {

namespace fs = std::filesystem;

std::optional<Eigen::Matrix3d> intrinsics_override(const SceneReadOptions& options, std::string* source) {
  if (options.intrinsics) {
    if (source) *source = "the intrinsics option";
    return check_intrinsics(*options.intrinsics, "intrinsics option");
  }
  if (!options.intrinsics_file.empty()) {
    if (source) *source = options.intrinsics_file;
    return read_intrinsics_file(options.intrinsics_file);
  }
  return std::nullopt;
}

SceneLayout detect_layout(const std::string& dir) {
  const fs::path d(dir);
  std::error_code ec;
  if (!fs::is_directory(d, ec)) throw Error(dir + ": not a folder (a scene is a folder of frames)");
  auto file = [&](const fs::path& p) { return fs::is_regular_file(p, ec); };
  if (file(d / "rgb.txt") && file(d / "groundtruth.txt")) return SceneLayout::tum;
  if (fs::is_directory(d / "color", ec) || fs::is_directory(d / "pose", ec)) {
    if (!list_numbered_files(d / "color", "frame-", ".color.jpg").empty() ||
        !list_numbered_files(d / "color", "frame-", ".color.png").empty() ||
        !list_numbered_files(d / "pose", "frame-", ".pose.txt").empty())
      return SceneLayout::scannet_sens;
    return SceneLayout::scannet;
  }
  if (!list_numbered_files(d, "frame-", ".pose.txt").empty() ||
      !list_numbered_files(d, "frame-", ".color.png").empty() ||
      !list_numbered_files(d, "frame-", ".color.jpg").empty())
    return SceneLayout::seven_scenes;
  throw Error(dir +
              ": no known scene layout: looked for rgb.txt + groundtruth.txt (TUM), color/ + pose/ "
              "(ScanNet), frame-NNNNNN.pose.txt (7-Scenes)");
}

namespace {

void check_files_exist(const Scene& scene) {
  std::error_code ec;
  for (const auto& f : scene.frames) {
    if (!fs::is_regular_file(f.color_path, ec))
      throw Error(f.color_path + ": colour image is missing (frame " + f.id + ")");
    if (!f.depth_path.empty() && !fs::is_regular_file(f.depth_path, ec))
      throw Error(f.depth_path + ": depth image is missing (frame " + f.id + ")");
  }
}

// Image sizes come from the first frame; every frame's K must fit them (later frames' images are checked
// against these sizes when they are decoded).
void check_images(Scene& scene, LayoutRead& read) {
  const Frame& first = scene.frames.front();
  const cv::Size color = read_image_size(first.color_path, false);
  scene.width = color.width;
  scene.height = color.height;
  const bool any_depth = !first.depth_path.empty();
  if (any_depth) {
    const cv::Size depth = read_image_size(first.depth_path, true);
    scene.depth_width = depth.width;
    scene.depth_height = depth.height;
    // Fail early on a depth image of the wrong pixel type.
    read_depth_image(first.depth_path, scene.depth_encoding);
  }
  for (auto& f : scene.frames) {
    check_image_matches_intrinsics(f.K, scene.width, scene.height, f.color_path, read.k_source);
    if (!any_depth) continue;
    if (read.depth_k_from_color)
      f.K_depth = scale_intrinsics(f.K, scene.width, scene.height, scene.depth_width, scene.depth_height);
    check_image_matches_intrinsics(f.K_depth, scene.depth_width, scene.depth_height, f.depth_path,
                                   read.depth_k_from_color ? read.k_source + " (scaled)" : read.k_source);
  }
}

}  // namespace

Scene read_scene(const std::string& dir, const SceneReadOptions& options) {
  const SceneLayout layout = options.layout ? *options.layout : detect_layout(dir);
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw Error(dir + ": not a folder (a scene is a folder of frames)");
  const fs::path d(dir);
  LayoutRead read;
  switch (layout) {
    case SceneLayout::scannet:
    case SceneLayout::scannet_sens:
      read = read_scannet_folder(d, layout, options);
      break;
    case SceneLayout::seven_scenes:
      read = read_seven_scenes_folder(d, options);
      break;
    case SceneLayout::tum:
      read = read_tum_folder(d, options);
      break;
  }
  Scene& scene = read.scene;
  scene.root = dir;
  scene.layout = layout;
  scene.intrinsics_source = read.k_source;
  if (scene.frames.empty())
    throw Error(dir + ": no usable frames (" + std::to_string(scene.skipped.size()) + " skipped" +
                (scene.skipped.empty()
                     ? ""
                     : ", e.g. frame " + scene.skipped.front().id + ": " + scene.skipped.front().reason) +
                ")");
  check_files_exist(scene);
  check_images(scene, read);
  if (options.verify_all_images)
    for (size_t i = 0; i < scene.frames.size(); ++i) {
      scene.load_color(i);
      scene.load_depth(i);
    }
  align_world(scene, read.world_z_up, options);
  return std::move(read.scene);
}

}  // namespace uniplane::host
