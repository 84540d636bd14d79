// The paper's RGB-only peer, NeuralRecon + sequential RANSAC: the network's occupancy alone (no plane
// heads, no decoder, no tracking) decides the surface. Each fragment runs in eval mode (run_fragment);
// its finest voxels with occupancy probability >= the threshold join one world voxel grid (a cell seen by
// several fragments counts once, host/gt/voxel_cloud.h); sequential RANSAC then finds planes in that
// cloud with normals from the cells' neighbourhoods, and each plane's boundary is the convex hull of its
// cells. Planes are built in the engine's z-up world and returned in the user's own frame.
#pragma once

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

#include "engine/vk/context.h"
#include "host/fragments/fragment_config.h"
#include "host/gt/sequential_ransac.h"
#include "host/gt/voxel_cloud.h"
#include "host/io/scene_reader.h"
#include "host/pipeline/pipeline.h"
#include "host/pipeline/pipeline_model.h"
#include "host/planes/plane_set.h"

namespace uniplane::pipeline {

struct NeuralReconRansacOptions {
  host::FragmentConfig fragments;  // keep_partial_tail is forced on (the end of the video too)
  host::SceneReadOptions read;
  size_t max_fragments = 0;          // 0: all
  double occupancy_threshold = 0.5;  // probability a finest voxel must reach to count as surface
  host::VoxelGraphOptions graph;
  host::SequentialRansacOptions ransac;
  // After each fragment: its index (0-based), the fragments to run, its occupied voxels and the world
  // cells so far.
  std::function<void(size_t index, size_t total, size_t occupied, size_t cells)> progress;
};

struct NeuralReconRansac {
  host::PlaneSet planes;               // the user's world frame
  std::vector<Eigen::Vector3d> cloud;  // the united cells' positions, z-up aligned world
  std::vector<int> cloud_plane;        // plane index (into planes) per cloud point, -1: none
  size_t fragments_run = 0;
  std::vector<ops::FragmentGrid> fragment_grids;  // of the fragments run, aligned world
  Eigen::Matrix4d world_from_input = Eigen::Matrix4d::Identity();
  double network_seconds = 0, ransac_seconds = 0;
};

// Throws Error naming the scene when it yields no fragment with 2 views.
NeuralReconRansac neuralrecon_ransac(vk::Context& ctx, PipelineModel& model, const ScenePlan& plan,
                                     const NeuralReconRansacOptions& options);
// Reads and plans the scene with the options' reading and fragment settings first.
NeuralReconRansac neuralrecon_ransac(vk::Context& ctx, PipelineModel& model, const std::string& scene_dir,
                                     const NeuralReconRansacOptions& options);

}  // namespace uniplane::pipeline
