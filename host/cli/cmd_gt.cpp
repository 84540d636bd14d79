// `uniplane gt DIR --out OUT`: plane ground truth from an RGB-D sequence: TSDF fusion of the depth on the
// GPU, marching cubes, plane segmentation of the mesh (host/gt/plane_segmentation.h), written as
// planes.json, planes.glb (colours and textures from the fused colour), planes_mesh.ply (PlanarRecon's id
// colours) and tsdf_mesh.ply (RGB vertex colours), all in the input's own world frame (built in the z-up
// world; run.json keeps the alignment). The --render picture looks at the z-up world.
#include <chrono>
#include <iostream>
#include <memory>

#include "host/cli/commands.h"
#include "host/cli/scene_mesh_options.h"
#include "host/gt/plane_outputs.h"
#include "host/gt/plane_render.h"
#include "host/gt/plane_visibility.h"
#include "host/util/atomic_file.h"

namespace uniplane::cli {

namespace {

struct GtArgs {
  SceneMeshArgs mesh;
  host::PlaneSegmentationOptions seg;
  std::string render;
};

}  // namespace

void add_gt_command(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("gt",
                                 "Plane ground truth from an RGB-D sequence (TSDF + marching cubes + "
                                 "plane segmentation): planes.json and planes_mesh.ply");
  auto a = std::make_shared<GtArgs>();
  add_scene_mesh_options(*cmd, a->mesh);
  cmd->add_option("--fit-distance", a->seg.fit_distance, "A plane holds its vertices within this (m)")
      ->capture_default_str();
  cmd->add_option("--grow-angle", a->seg.grow_angle_deg, "Region growing: vertex vs plane normal (degrees)")
      ->capture_default_str();
  cmd->add_option("--merge-angle", a->seg.merge_angle_deg,
                  "Neighbouring segments merge under this normal angle (degrees)")
      ->capture_default_str();
  cmd->add_option("--min-area", a->seg.min_area, "Smallest plane kept (m²)")->capture_default_str();
  cmd->add_option("--min-vertices", a->seg.min_vertices, "Fewest mesh vertices per plane")
      ->capture_default_str();
  cmd->add_option("--render", a->render, "Also write a PNG of the planes coloured by id");
  cmd->callback([a, &g] {
    const auto start = std::chrono::steady_clock::now();
    const host::SceneReadOptions read = scene_read_options(a->mesh);
    vk::Context ctx(context_options(g));
    const host::SceneMesh sm =
        host::reconstruct_scene_mesh(ctx, a->mesh.dir, read, a->mesh.fusion, a->mesh.cubes, std::cout);
    const auto t = std::chrono::steady_clock::now();
    const host::PlaneSegmentation seg = host::segment_planes(sm.mesh, a->seg, [](const std::string& stage) {
      std::cout << "plane segmentation: " << stage << "\n";
    });
    host::PlaneSet set = host::plane_set_from_labels(sm.mesh, seg.vertex_plane, seg.planes);
    host::PlaneVisibilityOptions vis;
    vis.max_depth = a->mesh.fusion.max_depth;
    host::set_plane_frames(set, sm.scene, sm.frames, vis);
    const double seg_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count();
    size_t planar = 0;
    for (int l : seg.vertex_plane) planar += l >= 0;
    double area = 0;
    for (const auto& p : set.planes) area += p.area();
    std::cout << set.planes.size() << " planes, " << area << " m², " << planar << " of "
              << sm.mesh.vertices.size() << " mesh vertices planar (" << seg_seconds << " s)\n";
    // Built in the reader's z-up world, written in the input's own (the alignment stays in run.json).
    const auto files =
        host::write_plane_outputs_in_input_world(a->mesh.out, set, sm.mesh, sm.scene.alignment);
    std::cout << "wrote " << files.planes_json << ", " << files.planes_glb << ", " << files.planes_mesh
              << ", " << files.mesh << ", run.json\n";
    nlohmann::json run = host::scene_mesh_report(sm, a->mesh.fusion);
    run["command"] = "gt";
    run["segmentation"] = {
        {"fit_distance", a->seg.fit_distance},       {"grow_angle_deg", a->seg.grow_angle_deg},
        {"merge_angle_deg", a->seg.merge_angle_deg}, {"min_area", a->seg.min_area},
        {"min_vertices", a->seg.min_vertices},       {"seconds", seg_seconds}};
    run["planes"] = set.planes.size();
    run["frame"] = "input world (the pose files' frame)";
    host::write_file_atomically(a->mesh.out + "/run.json", run.dump(2) + "\n");
    if (!a->render.empty()) {
      host::render_planes_png(a->render, set, {});
      std::cout << "wrote " << a->render << "\n";
    }
    finish_profile(ctx, g);
    std::cout << "total " << std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()
              << " s\n";
  });
}

}  // namespace uniplane::cli
