// `uniplane baseline ransac DIR --out OUT`: the depth-based peer of the paper's tables: the TSDF mesh of
// `uniplane gt` plus sequential RANSAC (host/gt/sequential_ransac.h), exported like any prediction
// (planes.json, planes_mesh.ply) in the input's own world frame, so `uniplane eval` scores it against GT
// in that frame.
#include <chrono>
#include <iostream>
#include <memory>

#include "host/cli/commands.h"
#include "host/cli/scene_mesh_options.h"
#include "host/gt/plane_outputs.h"
#include "host/gt/plane_render.h"
#include "host/gt/plane_visibility.h"
#include "host/gt/sequential_ransac.h"
#include "host/util/atomic_file.h"

namespace uniplane::cli {

namespace {

struct BaselineArgs {
  SceneMeshArgs mesh;
  host::SequentialRansacOptions ransac;
  std::string render;
};

}  // namespace

void add_baseline_command(CLI::App& app, GlobalOptions& g) {
  auto* baseline =
      app.add_subcommand("baseline", "Baselines exported like predictions (uniplane eval scores them)");
  baseline->require_subcommand(1);
  add_baseline_neuralrecon(*baseline, g);
  auto* cmd = baseline->add_subcommand("ransac", "TSDF mesh of the RGB-D frames + sequential RANSAC planes");
  auto a = std::make_shared<BaselineArgs>();
  add_scene_mesh_options(*cmd, a->mesh);
  cmd->add_option("--iterations", a->ransac.iterations, "Proposals per plane")->capture_default_str();
  cmd->add_option("--normal-angle", a->ransac.normal_angle_deg, "Inlier normal threshold (degrees)")
      ->capture_default_str();
  cmd->add_option("--distance", a->ransac.distance, "Inlier point-plane distance (m)")->capture_default_str();
  cmd->add_option("--min-proposal", a->ransac.min_proposal_vertices, "Stop below this many inlier vertices")
      ->capture_default_str();
  cmd->add_option("--min-vertices", a->ransac.min_plane_vertices, "Fewest vertices of a final plane")
      ->capture_default_str();
  cmd->add_option("--seed", a->ransac.seed, "Random seed")->capture_default_str();
  cmd->add_option("--render", a->render, "Also write a PNG of the planes coloured by id");
  cmd->callback([a, &g] {
    const auto start = std::chrono::steady_clock::now();
    const host::SceneReadOptions read = scene_read_options(a->mesh);
    vk::Context ctx(context_options(g));
    const host::SceneMesh sm =
        host::reconstruct_scene_mesh(ctx, a->mesh.dir, read, a->mesh.fusion, a->mesh.cubes, std::cout);
    const auto t = std::chrono::steady_clock::now();
    const host::PlaneSegmentation seg = host::sequential_ransac(sm.mesh, a->ransac);
    host::PlaneSet set = host::plane_set_from_labels(sm.mesh, seg.vertex_plane, seg.planes);
    host::PlaneVisibilityOptions vis;
    vis.max_depth = a->mesh.fusion.max_depth;
    host::set_plane_frames(set, sm.scene, sm.frames, vis);
    std::cout << "sequential RANSAC: " << set.planes.size() << " planes ("
              << std::chrono::duration<double>(std::chrono::steady_clock::now() - t).count() << " s)\n";
    // Built in the reader's z-up world, written in the input's own (the alignment stays in run.json).
    const auto files =
        host::write_plane_outputs_in_input_world(a->mesh.out, set, sm.mesh, sm.scene.alignment);
    std::cout << "wrote " << files.planes_json << ", " << files.planes_glb << ", " << files.planes_mesh
              << ", " << files.mesh << ", run.json\n";
    nlohmann::json run = host::scene_mesh_report(sm, a->mesh.fusion);
    run["command"] = "baseline ransac";
    run["ransac"] = {{"iterations", a->ransac.iterations},
                     {"normal_angle_deg", a->ransac.normal_angle_deg},
                     {"distance", a->ransac.distance},
                     {"min_proposal_vertices", a->ransac.min_proposal_vertices},
                     {"min_plane_vertices", a->ransac.min_plane_vertices},
                     {"seed", a->ransac.seed}};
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
