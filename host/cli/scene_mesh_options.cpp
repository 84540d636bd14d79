#include "host/cli/scene_mesh_options.h"

namespace uniplane::cli {

void add_scene_mesh_options(CLI::App& cmd, SceneMeshArgs& a) {
  cmd.add_option("dir", a.dir, "RGB-D scene folder (ScanNet, 7-Scenes or TUM layout)")->required();
  cmd.add_option("--out", a.out, "Output directory (planes.json, planes_mesh.ply, tsdf_mesh.ply, run.json)")
      ->required();
  cmd.add_option("--layout", a.layout, "Force the folder layout: scannet, scannet-sens, 7scenes, tum");
  cmd.add_flag("--keep-world", a.keep_world,
               "Use the input world as it is (it must be z-up): no up estimation, no floor shift");
  cmd.add_option("--voxel", a.fusion.voxel_size, "TSDF voxel size (m)")->capture_default_str();
  cmd.add_option("--trunc", a.fusion.truncation, "TSDF truncation distance (m)")->capture_default_str();
  cmd.add_option("--max-depth", a.fusion.max_depth, "Ignore depth beyond this (m)")->capture_default_str();
  cmd.add_option("--frame-step", a.fusion.frame_step, "Fuse every n-th frame")->capture_default_str();
  cmd.add_option("--behind-voxels", a.fusion.behind_voxels,
                 "TSDF: skip voxels more than this many voxels behind the surface (at most --trunc)")
      ->capture_default_str();
  cmd.add_flag("!--no-behind-dropoff", a.fusion.behind_dropoff,
               "TSDF: full weight behind the surface (default: 1 + sdf / trunc)");
  cmd.add_flag("!--no-color", a.fusion.color, "Do not fuse the colour images (mesh and planes uncoloured)");
}

host::SceneReadOptions scene_read_options(const SceneMeshArgs& a) {
  if (!(a.fusion.voxel_size > 0)) throw CLI::ValidationError("--voxel", "must be > 0");
  if (!(a.fusion.truncation >= a.fusion.voxel_size))
    throw CLI::ValidationError("--trunc", "must be at least the voxel size");
  if (!(a.fusion.max_depth > 0)) throw CLI::ValidationError("--max-depth", "must be > 0");
  if (a.fusion.frame_step < 1) throw CLI::ValidationError("--frame-step", "must be >= 1");
  if (!(a.fusion.behind_voxels > 0)) throw CLI::ValidationError("--behind-voxels", "must be > 0");
  return layout_read_options(a.layout, a.keep_world);
}

host::SceneReadOptions layout_read_options(const std::string& layout, bool keep_world) {
  host::SceneReadOptions r;
  if (!layout.empty()) {
    r.layout = host::parse_layout(layout);
    if (!r.layout) throw CLI::ValidationError("--layout", "unknown layout \"" + layout + "\"");
  }
  if (keep_world) {
    r.up = Eigen::Vector3d::UnitZ();
    r.use_gravity_file = false;
    r.estimate_up = false;
    r.floor = host::FloorMode::keep;
  }
  return r;
}

}  // namespace uniplane::cli
