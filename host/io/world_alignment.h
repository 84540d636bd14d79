// Re-expressing a scene's poses in the world the network expects: z up (gravity-aligned, as ScanNet) and,
// unless the layout's world is z-up already, the floor moved to z = 0 (PlanarRecon places fragment
// volumes from z = -0.2 m, just below a ScanNet floor).
#pragma once

#include <Eigen/Core>

#include <functional>
#include <string>
#include <vector>

#include "host/io/scene.h"
#include "host/io/scene_reader.h"
#include "host/io/surface_samples.h"

namespace uniplane::host {

// A gravity file holds 3 numbers: a unit vector (norm 1 ± 0.05) pointing DOWN in the scene's world.
Eigen::Vector3d read_gravity_file(const std::string& path);

// The smallest rotation taking `up` (any length > 0) to +z.
Eigen::Matrix3d rotation_up_to_z(const Eigen::Vector3d& up);

// What align_world decides, from the poses alone (input world, video order) and, when has_depth, the
// oriented surface samples `surfaces` returns (input world; called at most once); gravity_file: a gravity
// file to honour when it exists ("" for none). Throws Error on a bad options.up or gravity file.
WorldAlignment compute_world_alignment(const std::vector<Eigen::Matrix4d>& poses, bool has_depth,
                                       const std::function<std::vector<SurfaceSample>()>& surfaces,
                                       const std::string& gravity_file, bool world_z_up,
                                       const SceneReadOptions& options);

// Chooses up (options.up, else gravity-direction.txt, else the layout's +z when world_z_up, else an
// estimate), the floor shift (FloorMode), applies both to every pose and records them in scene.alignment.
void align_world(Scene& scene, bool world_z_up, const SceneReadOptions& options);

}  // namespace uniplane::host
