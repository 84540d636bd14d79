// `uniplane baseline neuralrecon-ransac SCENE --weights W --out OUT`: the paper's RGB-only peer: the
// network's occupancy per fragment (eval mode), the occupied finest voxels united on the world grid, and
// sequential RANSAC on that cloud (host/pipeline/neuralrecon_ransac.h), exported like any prediction
// (planes.json, planes.glb, planes_mesh.ply, voxels.ply with plane ids, run.json) in the input's own world
// frame, so `uniplane eval` scores it.
#include <chrono>
#include <iostream>
#include <memory>

#include <Eigen/Geometry>
#include <Eigen/LU>
#include <nlohmann/json.hpp>

#include "host/cli/commands.h"
#include "host/cli/network_options.h"
#include "host/export/ply_writer.h"
#include "host/gt/plane_outputs.h"
#include "host/gt/plane_render.h"
#include "host/pipeline/neuralrecon_ransac.h"
#include "host/planes/plane_transform.h"
#include "host/util/atomic_file.h"

namespace uniplane::cli {

namespace {

struct NeuralReconArgs {
  NetworkArgs net;
  std::string out, render;
  pipeline::NeuralReconRansacOptions options;
};

// The cloud as vertices (no faces) in the input frame, labelled with their plane ids.
host::PlyMesh cloud_mesh(const pipeline::NeuralReconRansac& r) {
  host::PlyMesh m;
  const Eigen::Matrix4d input_from_world = r.world_from_input.inverse();
  for (size_t i = 0; i < r.cloud.size(); ++i) {
    m.vertices.push_back((input_from_world * r.cloud[i].homogeneous()).head<3>());
    m.labels.push_back(r.cloud_plane[i]);
  }
  return m;
}

void run(NeuralReconArgs& a, const GlobalOptions& g) {
  const auto start = std::chrono::steady_clock::now();
  const pipeline::ReconstructOptions ro = reconstruct_options(a.net);
  a.options.fragments = ro.fragments;
  a.options.read = ro.read;
  a.options.max_fragments = ro.max_fragments;
  a.options.progress = [](size_t index, size_t total, size_t occupied, size_t cells) {
    std::cout << "fragment " << index + 1 << "/" << total << ": " << occupied << " occupied voxels, " << cells
              << " world cells" << std::endl;
  };
  vk::Context ctx(context_options(g));
  const std::unique_ptr<pipeline::PipelineModel> model = load_model(ctx, a.net);
  const pipeline::NeuralReconRansac r = pipeline::neuralrecon_ransac(ctx, *model, a.net.dir, a.options);
  std::cout << "sequential RANSAC: " << r.planes.planes.size() << " planes from " << r.cloud.size()
            << " voxels (" << r.ransac_seconds << " s)\n";
  const host::PlaneOutputFiles files = host::write_plane_outputs(a.out, r.planes, host::PlyMesh{});
  const std::string voxels = a.out + "/voxels.ply";
  host::write_ply(voxels, cloud_mesh(r));
  const auto& ro_ransac = a.options.ransac;
  nlohmann::json run = {
      {"command", "baseline neuralrecon-ransac"},
      {"scene", a.net.dir},
      {"weights", a.net.weights.empty() ? nlohmann::json(nullptr) : nlohmann::json(a.net.weights)},
      {"random_weights", a.net.weights.empty()},
      {"config", model->config().to_json()},
      {"fragments_run", r.fragments_run},
      {"occupancy_threshold", a.options.occupancy_threshold},
      {"voxels", r.cloud.size()},
      {"ransac",
       {{"iterations", ro_ransac.iterations},
        {"normal_angle_deg", ro_ransac.normal_angle_deg},
        {"distance", ro_ransac.distance},
        {"min_proposal_vertices", ro_ransac.min_proposal_vertices},
        {"min_plane_vertices", ro_ransac.min_plane_vertices},
        {"seed", ro_ransac.seed}}},
      {"planes", r.planes.planes.size()},
      {"frame", "input world (the pose files' frame)"},
      {"world_from_input", pipeline::matrix_json(r.world_from_input)},
      {"seconds",
       {{"network", r.network_seconds},
        {"ransac", r.ransac_seconds},
        {"total", std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()}}}};
  host::write_file_atomically(a.out + "/run.json", run.dump(2) + "\n");
  std::cout << "wrote " << files.planes_json << ", " << files.planes_glb << ", " << files.planes_mesh << ", "
            << voxels << ", run.json\n";
  if (!a.render.empty() && !r.planes.planes.empty()) {  // the picture looks at the z-up world
    host::render_planes_png(a.render, host::transform_plane_set(r.planes, r.world_from_input), {});
    std::cout << "wrote " << a.render << "\n";
  }
  finish_profile(ctx, g);
}

}  // namespace

void add_baseline_neuralrecon(CLI::App& baseline, GlobalOptions& g) {
  auto* cmd = baseline.add_subcommand(
      "neuralrecon-ransac",
      "RGB-only peer: the network's occupied voxels over every fragment + sequential RANSAC planes");
  auto a = std::make_shared<NeuralReconArgs>();
  add_network_options(*cmd, a->net, false);
  cmd->add_option("-o,--out", a->out, "Output directory")->required();
  cmd->add_option("--occupancy", a->options.occupancy_threshold, "Occupancy probability of a surface voxel")
      ->capture_default_str();
  auto& r = a->options.ransac;
  cmd->add_option("--iterations", r.iterations, "Proposals per plane")->capture_default_str();
  cmd->add_option("--normal-angle", r.normal_angle_deg, "Inlier normal threshold (degrees)")
      ->capture_default_str();
  cmd->add_option("--distance", r.distance, "Inlier point-plane distance (m)")->capture_default_str();
  cmd->add_option("--min-proposal", r.min_proposal_vertices, "Stop below this many inlier voxels")
      ->capture_default_str();
  cmd->add_option("--min-voxels", r.min_plane_vertices, "Fewest voxels of a final plane")
      ->capture_default_str();
  cmd->add_option("--ransac-seed", r.seed, "RANSAC's random seed")->capture_default_str();
  cmd->add_option("--render", a->render, "Also write a PNG of the planes coloured by id");
  cmd->callback([a, &g] {
    check_network_options(a->net);
    if (!(a->options.occupancy_threshold > 0 && a->options.occupancy_threshold < 1))
      throw CLI::ValidationError("--occupancy", "must be in (0, 1)");
    run(*a, g);
  });
}

}  // namespace uniplane::cli
