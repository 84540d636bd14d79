#include "host/fragments/fragment_config.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <set>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"
#include "host/util/atomic_file.h"

namespace uniplane::host {
namespace {

const std::set<std::string>& field_names() {
  static const std::set<std::string> names = {"keyframe_min_angle_deg",
                                              "keyframe_min_distance_m",
                                              "views_per_fragment",
                                              "keep_partial_tail",
                                              "first_frame_after_fragment_is_keyframe",
                                              "volume_voxels",
                                              "voxel_size_m",
                                              "frustum_depth_m",
                                              "volume_floor_z_m",
                                              "snap_voxels",
                                              "grid_origin_m"};
  return names;
}

void require(bool ok, const std::string& field, const std::string& rule) {
  if (!ok) throw Error("fragment config: " + field + " " + rule);
}

template <typename T>
void get(const nlohmann::json& j, const char* name, T& value) {
  if (!j.contains(name)) return;
  try {
    value = j.at(name).get<T>();
  } catch (const nlohmann::json::exception& e) {
    throw Error(std::string("fragment config: field '") + name + "' has the wrong type: " + e.what());
  }
}

}  // namespace

void validate(const FragmentConfig& c) {
  require(std::isfinite(c.keyframe_min_angle_deg) && c.keyframe_min_angle_deg > 0 &&
              c.keyframe_min_angle_deg < 180,
          "keyframe_min_angle_deg", "must be in (0, 180)");
  require(std::isfinite(c.keyframe_min_distance_m) && c.keyframe_min_distance_m > 0,
          "keyframe_min_distance_m", "must be > 0");
  require(
      c.views_per_fragment >= 1 && c.views_per_fragment <= limits::kMaxViewsPerFragment, "views_per_fragment",
      "must be in [1, " + std::to_string(limits::kMaxViewsPerFragment) + "] (engine/util/input_limits.h)");
  require(c.snap_voxels >= 1, "snap_voxels", "must be >= 1");
  for (int v : c.volume_voxels)
    require(v >= 1 && v % c.snap_voxels == 0, "volume_voxels",
            "must be >= 1 and multiples of snap_voxels (" + std::to_string(c.snap_voxels) + ")");
  for (int v : c.volume_voxels)
    require(v <= limits::kMaxFragmentVoxelsPerAxis, "volume_voxels",
            "must be at most " + std::to_string(limits::kMaxFragmentVoxelsPerAxis) +
                " per axis (engine/util/input_limits.h)");
  require(std::isfinite(c.voxel_size_m) && c.voxel_size_m > 0, "voxel_size_m", "must be > 0");
  require(std::isfinite(c.frustum_depth_m) && c.frustum_depth_m > 0, "frustum_depth_m", "must be > 0");
  require(std::isfinite(c.volume_floor_z_m), "volume_floor_z_m", "must be finite");
  for (double g : c.grid_origin_m) require(std::isfinite(g), "grid_origin_m", "must be finite");
}

void to_json(nlohmann::json& j, const FragmentConfig& c) {
  j = nlohmann::json{{"keyframe_min_angle_deg", c.keyframe_min_angle_deg},
                     {"keyframe_min_distance_m", c.keyframe_min_distance_m},
                     {"views_per_fragment", c.views_per_fragment},
                     {"keep_partial_tail", c.keep_partial_tail},
                     {"first_frame_after_fragment_is_keyframe", c.first_frame_after_fragment_is_keyframe},
                     {"volume_voxels", c.volume_voxels},
                     {"voxel_size_m", c.voxel_size_m},
                     {"frustum_depth_m", c.frustum_depth_m},
                     {"volume_floor_z_m", c.volume_floor_z_m},
                     {"snap_voxels", c.snap_voxels},
                     {"grid_origin_m", c.grid_origin_m}};
}

void from_json(const nlohmann::json& j, FragmentConfig& c) {
  if (!j.is_object()) throw Error("fragment config: expected a JSON object");
  for (const auto& [key, _] : j.items())
    if (!field_names().count(key)) throw Error("fragment config: unknown field '" + key + "'");
  get(j, "keyframe_min_angle_deg", c.keyframe_min_angle_deg);
  get(j, "keyframe_min_distance_m", c.keyframe_min_distance_m);
  get(j, "views_per_fragment", c.views_per_fragment);
  get(j, "keep_partial_tail", c.keep_partial_tail);
  get(j, "first_frame_after_fragment_is_keyframe", c.first_frame_after_fragment_is_keyframe);
  get(j, "volume_voxels", c.volume_voxels);
  get(j, "voxel_size_m", c.voxel_size_m);
  get(j, "frustum_depth_m", c.frustum_depth_m);
  get(j, "volume_floor_z_m", c.volume_floor_z_m);
  get(j, "snap_voxels", c.snap_voxels);
  get(j, "grid_origin_m", c.grid_origin_m);
}

FragmentConfig load_fragment_config(const std::string& path) {
  limits::check_file_size(path, limits::kMaxJsonFileBytes, "the size of a JSON config");
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the fragment config");
  FragmentConfig c;
  try {
    from_json(nlohmann::json::parse(in), c);
    validate(c);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  } catch (const Error& e) {
    throw Error(path + ": " + e.what());
  }
  return c;
}

void save_fragment_config(const std::string& path, const FragmentConfig& config) {
  validate(config);
  write_file_atomically(path, nlohmann::json(config).dump(2) + "\n");
}

}  // namespace uniplane::host
