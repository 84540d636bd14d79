#include "host/io/scene.h"

#include <algorithm>
#include <cctype>

#include "engine/util/error.h"
#include "host/io/image_files.h"

namespace uniplane::host {

const char* layout_name(SceneLayout layout) {
  switch (layout) {
    case SceneLayout::scannet:
      return "scannet";
    case SceneLayout::scannet_sens:
      return "scannet-sens";
    case SceneLayout::seven_scenes:
      return "7scenes";
    case SceneLayout::tum:
      return "tum";
  }
  return "?";
}

std::optional<SceneLayout> parse_layout(const std::string& name) {
  std::string n = name;
  std::transform(n.begin(), n.end(), n.begin(), [](unsigned char c) { return std::tolower(c); });
  if (n == "scannet") return SceneLayout::scannet;
  if (n == "scannet-sens" || n == "scannet_sens" || n == "sens") return SceneLayout::scannet_sens;
  if (n == "7scenes" || n == "7-scenes" || n == "sevenscenes" || n == "tsdf-fusion")
    return SceneLayout::seven_scenes;
  if (n == "tum") return SceneLayout::tum;
  return std::nullopt;
}

const char* up_source_name(UpSource source) {
  switch (source) {
    case UpSource::layout:
      return "layout (world is z-up)";
    case UpSource::option:
      return "--up option";
    case UpSource::gravity_file:
      return "gravity-direction.txt";
    case UpSource::cameras:
      return "estimated from camera axes";
    case UpSource::cameras_and_depth:
      return "estimated from camera axes and depth normals";
    case UpSource::assumed:
      return "input +z assumed (estimation off)";
  }
  return "?";
}

cv::Mat Scene::load_color(size_t i) const {
  if (i >= frames.size())
    throw Error("Scene::load_color: frame " + std::to_string(i) + " out of range (the scene has " +
                std::to_string(frames.size()) + " frames)");
  return read_color_image(frames[i].color_path, width, height);
}

cv::Mat Scene::load_depth(size_t i, double max_depth_m) const {
  if (i >= frames.size())
    throw Error("Scene::load_depth: frame " + std::to_string(i) + " out of range (the scene has " +
                std::to_string(frames.size()) + " frames)");
  if (!has_depth() || frames[i].depth_path.empty()) return {};
  return read_depth_image(frames[i].depth_path, depth_encoding, depth_width, depth_height, max_depth_m);
}

}  // namespace uniplane::host
