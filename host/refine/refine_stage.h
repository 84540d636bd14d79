// Refinement as a stage after reconstruction: the planes (in the user's world frame, as reconstruct
// exports them) taken into the scene's aligned world, refined against the video's frames
// (refine_planes), and handed back in the user's frame, textured (for the glb) and plain (for planes.json),
// with a JSON summary for run.json.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <iosfwd>

#include "host/io/scene.h"
#include "host/planes/plane_set.h"
#include "host/refine/refine_planes.h"

namespace uniplane::host {

struct RefinedPlanes {
  PlaneSet textured;      // input world; each refined plane a textured fan mesh baked from f_c
  PlaneSet plain;         // the same planes without textures (planes.json, planes_mesh.ply)
  nlohmann::json report;  // PSNR before / after on the held-out frames, steps, planes refined, model
  RefineResult result;    // in the aligned world
};

// `input_world` in the scene's input frame (world_from_input maps it to the aligned world the scene's
// poses are in). Throws Error (refine_planes') when no plane can be refined.
RefinedPlanes refine_in_input_world(vk::Context& ctx, const Scene& scene, const PlaneSet& input_world,
                                    const Eigen::Matrix4d& world_from_input, const RefineOptions& options,
                                    std::ostream& progress);

// The refinement's summary (run.json's "refine", refine.json): planes, frames, PSNR and MSE before / after,
// steps, the model and, for the MLPs, their initial fit.
nlohmann::json refine_report(const RefineResult& r, const RefineOptions& options);

}  // namespace uniplane::host
