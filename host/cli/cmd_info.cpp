// `uniplane info DIR`: reads a posed-video folder (ScanNet, 7-Scenes, TUM, or a `uniplane synth` scene)
// and prints its layout, frames, K, the up vector used and where it came from, bounds, keyframes and
// fragments. Bad input ends in one line naming the file and the rule, and a non-zero exit.
#include <iostream>
#include <memory>
#include <sstream>

#include "engine/util/error.h"
#include "host/cli/commands.h"
#include "host/fragments/fragment_config.h"
#include "host/fragments/fragments.h"
#include "host/fragments/scene_summary.h"
#include "host/io/scene_reader.h"

namespace uniplane::cli {

namespace {

struct InfoArgs {
  std::string dir, layout, up, intrinsics, tum_camera, config, floor = "auto";
  double tum_tolerance = 0.02, fps = 30;
  bool verify = false, no_estimate = false;
};

std::vector<double> parse_list(const std::string& text, size_t count, const std::string& option) {
  std::vector<double> v;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw Error(option + " " + text + ": '" + item + "' is not a number");
    }
  }
  if (v.size() != count)
    throw Error(option + " " + text + ": expected " + std::to_string(count) + " comma-separated numbers");
  return v;
}

}  // namespace

void add_info_command(CLI::App& app, GlobalOptions& g) {
  (void)g;  // host-side only
  auto* cmd = app.add_subcommand("info",
                                 "Read a posed RGB(-D) video folder and print its layout, frames, K, "
                                 "up vector, bounds, keyframes and fragments");
  auto a = std::make_shared<InfoArgs>();
  cmd->add_option("dir", a->dir, "Scene folder")->required();
  cmd->add_option("--layout", a->layout, "Force the layout: scannet, scannet-sens, 7scenes, tum");
  cmd->add_option("--up", a->up,
                  "World up in the input world as x,y,z (else gravity-direction.txt, else estimated)");
  cmd->add_option("--intrinsics", a->intrinsics,
                  "fx,fy,cx,cy or a file of 9, 16 or 4 numbers (overrides the scene's)");
  cmd->add_option("--tum-camera", a->tum_camera,
                  "TUM camera when no intrinsics are given: fr1, fr2, fr3, default");
  cmd->add_option("--tum-tolerance", a->tum_tolerance, "TUM timestamp association tolerance (s)")
      ->capture_default_str();
  cmd->add_option("--fps", a->fps, "Frame rate for layouts without timestamps")->capture_default_str();
  cmd->add_option("--floor", a->floor, "Floor height: auto, depth, camera-height, keep")
      ->check(CLI::IsMember({"auto", "depth", "camera-height", "keep"}))
      ->capture_default_str();
  cmd->add_flag("--no-estimate-up", a->no_estimate, "Take the input +z as up when nothing else says");
  cmd->add_option("--config", a->config, "Fragment config JSON (keyframe and volume parameters)");
  cmd->add_flag("--verify", a->verify, "Decode every image now (finds corrupt or mis-sized files)");
  cmd->callback([a] {
    host::SceneReadOptions o;
    if (!a->layout.empty()) {
      o.layout = host::parse_layout(a->layout);
      if (!o.layout) throw Error("--layout " + a->layout + ": unknown (scannet, scannet-sens, 7scenes, tum)");
    }
    if (!a->up.empty()) {
      const auto v = parse_list(a->up, 3, "--up");
      o.up = Eigen::Vector3d(v[0], v[1], v[2]);
    }
    if (!a->intrinsics.empty()) {
      if (a->intrinsics.find(',') != std::string::npos) {
        const auto v = parse_list(a->intrinsics, 4, "--intrinsics");
        Eigen::Matrix3d K = Eigen::Matrix3d::Identity();
        K(0, 0) = v[0], K(1, 1) = v[1], K(0, 2) = v[2], K(1, 2) = v[3];
        o.intrinsics = K;
      } else {
        o.intrinsics_file = a->intrinsics;
      }
    }
    o.tum_camera = a->tum_camera;
    o.tum_max_time_difference_s = a->tum_tolerance;
    o.fps = a->fps;
    o.estimate_up = !a->no_estimate;
    o.verify_all_images = a->verify;
    o.floor = a->floor == "depth"           ? host::FloorMode::depth
              : a->floor == "camera-height" ? host::FloorMode::camera_height
              : a->floor == "keep"          ? host::FloorMode::keep
                                            : host::FloorMode::automatic;
    const host::FragmentConfig config =
        a->config.empty() ? host::FragmentConfig{} : host::load_fragment_config(a->config);
    const host::Scene scene = host::read_scene(a->dir, o);
    const host::FragmentPlan plan = host::plan_fragments(host::camera_views(scene), config);
    host::SceneSummaryOptions so;
    so.layout_forced = o.layout.has_value();
    std::cout << host::describe_scene(scene, plan, config, so);
  });
}

}  // namespace uniplane::cli
