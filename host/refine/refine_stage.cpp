#include "host/refine/refine_stage.h"

#include <Eigen/LU>

#include "host/planes/plane_transform.h"
#include "host/refine/textured_export.h"

namespace uniplane::host {

RefinedPlanes refine_in_input_world(vk::Context& ctx, const Scene& scene, const PlaneSet& input_world,
                                    const Eigen::Matrix4d& world_from_input, const RefineOptions& options,
                                    std::ostream& progress) {
  RefinedPlanes out;
  const PlaneSet aligned = transform_plane_set(input_world, world_from_input);
  out.result = refine_planes(ctx, scene, aligned, options, progress);
  const RefineResult& r = out.result;
  out.textured = transform_plane_set(textured_plane_set(aligned, r.refined), world_from_input.inverse());
  out.plain = out.textured;
  for (auto& p : out.plain.planes) p.texture.reset();
  out.report = {{"planes_refined", r.refined.planes()},
                {"model", options.mlp ? "mlp" : "samples"},
                {"frames", r.views.frames.size()},
                {"train_views", r.train_views.size()},
                {"heldout_views", r.val_views.size()},
                {"width", r.views.width},
                {"height", r.views.height},
                {"steps", r.steps},
                {"best_step", r.best_step},
                {"psnr_heldout_before", r.psnr_before},
                {"psnr_heldout_after", r.psnr_after},
                {"train_mse_before", r.train_loss_before},
                {"train_mse_after", r.train_loss_after}};
  return out;
}

}  // namespace uniplane::host
