#include "host/gt/scene_mesh.h"

#include <chrono>

#include "engine/util/error.h"

namespace uniplane::host {

namespace {

double since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
}

}  // namespace

SceneMesh reconstruct_scene_mesh(vk::Context& ctx, const std::string& dir, const SceneReadOptions& read,
                                 const DepthFusionOptions& fusion, const MarchingCubesOptions& cubes,
                                 std::ostream& log) {
  SceneMesh out;
  auto t = std::chrono::steady_clock::now();
  out.scene = read_scene(dir, read);
  out.read_seconds = since(t);
  for (const auto& w : out.scene.warnings) log << "warning: " << w << "\n";
  log << dir << ": " << layout_name(out.scene.layout) << ", " << out.scene.size() << " frames, depth "
      << out.scene.depth_width << "x" << out.scene.depth_height << "; up from "
      << up_source_name(out.scene.alignment.up_source) << " (tilt " << out.scene.alignment.tilt_deg
      << "°), floor " << out.scene.alignment.floor_source << "\n";
  out.frames = fused_frames(out.scene, fusion);
  t = std::chrono::steady_clock::now();
  const ops::TsdfHostVolume volume = fuse_depth(ctx, out.scene, fusion, [&](size_t done, size_t total) {
    log << "\rTSDF fusion: " << done << "/" << total << " frames" << (done == total ? "\n" : "")
        << std::flush;
  });
  out.fusion_seconds = since(t);
  out.grid = volume.grid;
  log << "TSDF volume " << volume.grid.dims[0] << " x " << volume.grid.dims[1] << " x " << volume.grid.dims[2]
      << " voxels of " << volume.grid.voxel_size << " m, truncation " << volume.truncation << " m, "
      << out.fusion_seconds << " s\n";
  t = std::chrono::steady_clock::now();
  out.mesh = marching_cubes(volume, cubes);
  out.mesh_seconds = since(t);
  log << "marching cubes: " << out.mesh.vertices.size() << " vertices, " << out.mesh.faces.size()
      << " faces, " << out.mesh_seconds << " s\n";
  if (out.mesh.faces.empty())
    throw Error(dir + ": the fused volume holds no surface (check depth and poses)");
  return out;
}

nlohmann::json scene_mesh_report(const SceneMesh& sm, const DepthFusionOptions& fusion) {
  const auto& a = sm.scene.alignment;
  nlohmann::json world_from_input = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    world_from_input.push_back({a.world_from_input(r, 0), a.world_from_input(r, 1), a.world_from_input(r, 2),
                                a.world_from_input(r, 3)});
  return {{"scene",
           {{"root", sm.scene.root},
            {"layout", layout_name(sm.scene.layout)},
            {"frames", sm.scene.size()},
            {"fused_frames", sm.frames.size()},
            {"up_source", up_source_name(a.up_source)},
            {"tilt_deg", a.tilt_deg},
            {"floor_source", a.floor_source},
            {"floor_shift_m", a.floor_shift_m},
            {"world_from_input", world_from_input}}},
          {"fusion",
           {{"voxel_size", fusion.voxel_size},
            {"truncation", fusion.truncation},
            {"max_depth", fusion.max_depth},
            {"frame_step", fusion.frame_step},
            {"behind_voxels", fusion.behind_voxels},
            {"behind_dropoff", fusion.behind_dropoff},
            {"color", fusion.color},
            {"origin", sm.grid.origin},
            {"dims", sm.grid.dims}}},
          {"mesh", {{"vertices", sm.mesh.vertices.size()}, {"faces", sm.mesh.faces.size()}}},
          {"seconds",
           {{"read", sm.read_seconds}, {"fusion", sm.fusion_seconds}, {"marching_cubes", sm.mesh_seconds}}}};
}

}  // namespace uniplane::host
