// Options shared by the commands that rebuild a scene's mesh from RGB-D (`gt`, `baseline ransac`):
// scene reading, TSDF fusion and marching cubes.
#pragma once

#include <CLI/CLI.hpp>

#include <string>

#include "host/gt/scene_mesh.h"

namespace uniplane::cli {

struct SceneMeshArgs {
  std::string dir, out, layout;
  bool keep_world = false;
  host::DepthFusionOptions fusion;
  host::MarchingCubesOptions cubes;
};

void add_scene_mesh_options(CLI::App& cmd, SceneMeshArgs& a);
// Checks the values; throws CLI::ValidationError naming the option.
host::SceneReadOptions scene_read_options(const SceneMeshArgs& a);
// The reading options every scene command shares: a forced --layout (CLI::ValidationError when unknown)
// and --keep-world (the input world taken as z-up: no up estimation, no floor shift).
host::SceneReadOptions layout_read_options(const std::string& layout, bool keep_world);

}  // namespace uniplane::cli
