#include "host/refine/refine_stage.h"

#include <Eigen/LU>

#include "host/planes/plane_transform.h"
#include "host/refine/textured_export.h"

namespace uniplane::host {

nlohmann::json refine_report(const RefineResult& r, const RefineOptions& options) {
  nlohmann::json report = {{"planes_refined", r.refined.planes()},
                           {"model", options.mlp ? "mlp" : "samples"},
                           {"frames", r.views.frames},
                           {"train_views", r.train_views.size()},
                           {"heldout_views", r.val_views.size()},
                           {"width", r.views.width},
                           {"height", r.views.height},
                           {"steps", r.steps},
                           {"best_step", r.best_step},
                           {"psnr_heldout_before", r.psnr_before},
                           {"psnr_heldout_after", r.psnr_after},
                           {"train_mse_before", r.train_loss_before},
                           {"train_mse_after", r.train_loss_after},
                           {"depth_softness", options.depth_softness},
                           {"multiview", options.multiview},
                           {"photometric_geometry", options.photometric_geometry}};
  if (r.alignment.iterations > 0)
    report["multiview_alignment"] = {{"iterations", r.alignment.iterations},
                                     {"robust_loss", r.alignment.loss},
                                     {"psnr_heldout_aligned", r.psnr_aligned}};
  if (options.mlp)
    report["mlp_fit"] = {{"radius_rms_m", r.mlp_fit.radius_rms},
                         {"radius_rms_least_squares_m", r.mlp_fit.radius_rms_lsq},
                         {"colour_rms", r.mlp_fit.colour_rms},
                         {"colour_rms_least_squares", r.mlp_fit.colour_rms_lsq},
                         {"psnr_heldout_fitted", r.psnr_mlp_init}};
  return report;
}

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
  out.report = refine_report(r, options);
  return out;
}

}  // namespace uniplane::host
