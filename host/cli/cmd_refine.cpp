// `uniplane refine SCENE --planes IN -o OUT`: planes refined by differentiable rasterization against the
// scene's frames (host/refine/refine_planes.h), written in the input's own world frame: OUT/planes.json,
// OUT/planes.glb (textured meshes baked from the colour function), OUT/compare.png (held-out frames:
// before | after | real), OUT/novel_view.png (the refined planes from a viewpoint beside the video) and
// OUT/refine.json (PSNR before and after, steps, and with --perturb or --gt the plane errors).
#include <Eigen/Geometry>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <filesystem>
#include <iostream>
#include <memory>

#include "engine/util/error.h"
#include "host/cli/commands.h"
#include "host/eval/scene_eval.h"
#include "host/export/glb_writer.h"
#include "host/export/planes_json.h"
#include "host/export/ply_writer.h"
#include "host/io/scene_reader.h"
#include "host/planes/plane_transform.h"
#include "host/refine/plane_errors.h"
#include "host/refine/plane_input.h"
#include "host/refine/refine_planes.h"
#include "host/refine/refine_stage.h"
#include "host/refine/textured_export.h"
#include "host/util/atomic_file.h"

namespace uniplane::cli {

namespace {

struct RefineArgs {
  std::string scene, planes, out, gt, eval_gt;
  host::RefineOptions refine;
  bool perturb = false;
  host::PlanePerturbation perturbation;
  int novel_width = 320;
};

void write_png(const std::string& path, const cv::Mat& rgb) {
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> png;
  if (!cv::imencode(".png", bgr, png)) throw Error(path + ": PNG encoding failed");
  host::write_file_atomically(
      path, [&](std::ostream& o) { o.write(reinterpret_cast<const char*>(png.data()), long(png.size())); },
      true);
}

cv::Mat to_mat(const float* rgb, int64_t w, int64_t h) {
  cv::Mat m(int(h), int(w), CV_8UC3);
  for (int64_t i = 0; i < w * h * 3; ++i)
    m.data[i] = uint8_t(std::lround(255.0 * std::clamp(double(rgb[i]), 0.0, 1.0)));
  return m;
}

// Up to three held-out frames, one row each: rendered before | rendered after | real.
void write_comparison(vk::Context& ctx, const std::string& path, const host::RefineResult& r, float tau) {
  std::vector<int> which(r.val_views.begin(),
                         r.val_views.begin() + std::min<std::ptrdiff_t>(3, std::ssize(r.val_views)));
  const auto before = host::render_views(ctx, r.views, which, r.initial, r.background, tau);
  const auto after = host::render_views(ctx, r.views, which, r.refined, r.background, tau);
  const auto real = r.views.images_of(which);
  const int64_t w = r.views.width, h = r.views.height, per = w * h * 3;
  std::vector<cv::Mat> rows;
  for (size_t k = 0; k < which.size(); ++k) {
    cv::Mat row;
    cv::hconcat(
        std::vector<cv::Mat>{to_mat(&before[size_t(per) * k], w, h), to_mat(&after[size_t(per) * k], w, h),
                             to_mat(&real[size_t(per) * k], w, h)},
        row);
    rows.push_back(row);
  }
  cv::Mat all;
  cv::vconcat(rows, all);
  write_png(path, all);
}

// The refined planes from beside the video: the middle frame's camera moved 0.6 m back and 0.3 m up
// (its own axes) and turned 15° about the world z axis.
void write_novel_view(vk::Context& ctx, const std::string& path, const host::RefineResult& r, int width,
                      float tau) {
  host::RefineViews v = r.views;
  const int mid = int(v.views() / 2);
  Eigen::Matrix4d pose;
  for (int i = 0; i < 16; ++i) pose(i / 4, i % 4) = v.poses[size_t(16 * mid + i)];
  const Eigen::Matrix3d turn =
      Eigen::AngleAxisd(15.0 * M_PI / 180.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  Eigen::Matrix4d moved = pose;
  moved.block<3, 3>(0, 0) = turn * pose.block<3, 3>(0, 0);
  moved.block<3, 1>(0, 3) += pose.block<3, 3>(0, 0) * Eigen::Vector3d(0, -0.3, -0.6);
  const double s = double(width) / double(v.width);
  host::RefineViews novel;
  novel.width = width;
  novel.height = std::lround(double(v.height) * s);
  novel.frames = {0};
  for (int j = 0; j < 4; ++j)
    novel.intrinsics.push_back(float(j < 2 ? v.intrinsics[size_t(4 * mid + j)] * s
                                           : (v.intrinsics[size_t(4 * mid + j)] + 0.5) * s - 0.5));
  for (int i = 0; i < 16; ++i) novel.poses.push_back(float(moved(i / 4, i % 4)));
  const auto img = host::render_views(ctx, novel, {0}, r.refined, r.background, tau);
  write_png(path, to_mat(img.data(), novel.width, novel.height));
}

nlohmann::json errors_json(const host::PlaneSetErrors& e) {
  nlohmann::json planes = nlohmann::json::array();
  for (const auto& p : e.planes)
    planes.push_back({{"id", p.id},
                      {"normal_deg", p.normal_deg},
                      {"offset_m", p.offset_m},
                      {"boundary_iou", p.boundary_iou},
                      {"true_area", p.true_area}});
  return {{"matched", e.matched},
          {"normal_deg", e.normal_deg},
          {"offset_m", e.offset_m},
          {"boundary_iou", e.boundary_iou},
          {"boundary_iou_area_weighted", e.boundary_iou_area_weighted},
          {"normal_deg_area_weighted", e.normal_deg_area_weighted},
          {"offset_m_area_weighted", e.offset_m_area_weighted},
          {"planes", planes}};
}

}  // namespace

void add_refine_command(CLI::App& app, GlobalOptions& g) {
  auto* cmd = app.add_subcommand("refine",
                                 "Refine planes by differentiable rasterization against a posed RGB video; "
                                 "planes.json, textured planes.glb, comparison and novel-view PNGs");
  auto a = std::make_shared<RefineArgs>();
  cmd->add_option("scene", a->scene, "Scene folder (any reader's layout)")->required();
  cmd->add_option("--planes", a->planes,
                  "planes.json to refine (input world frame); planes without polygons take the convex "
                  "boundary of their vertices in the planes_mesh.ply beside it")
      ->required();
  cmd->add_option("-o,--out", a->out, "Output folder")->required();
  cmd->add_option("--gt", a->gt, "True planes.json (input world): plane errors before and after");
  cmd->add_option(
      "--eval-gt", a->eval_gt,
      "True plane mesh (planes_mesh.ply or its folder, input world): F-score and VOI before and after");
  cmd->add_flag("--perturb", a->perturb,
                "Perturb the input planes first (tilt, shift, shrink); they are then the truth unless --gt");
  cmd->add_option("--perturb-normal-deg", a->perturbation.normal_deg)->capture_default_str();
  cmd->add_option("--perturb-offset", a->perturbation.offset_m, "metres")->capture_default_str();
  cmd->add_option("--perturb-shrink", a->perturbation.shrink)->capture_default_str();
  cmd->add_option("--perturb-seed", a->perturbation.seed)->capture_default_str();
  auto& o = a->refine;
  cmd->add_option("--frames", o.frames, "Frames used (evenly spaced)")->capture_default_str();
  cmd->add_option("--holdout-every", o.holdout_every, "Every n-th frame is held out")->capture_default_str();
  cmd->add_option("--width", o.width, "Working image width")->capture_default_str();
  cmd->add_option("--batch", o.batch_views, "Training frames per step")->capture_default_str();
  cmd->add_option("--steps", o.max_steps, "Most optimizer steps")->capture_default_str();
  cmd->add_option("--eval-every", o.eval_every, "Steps between held-out evaluations")->capture_default_str();
  cmd->add_option("--patience", o.patience, "Evaluations without improvement before stopping")
      ->capture_default_str();
  cmd->add_option("--tau", o.tau, "Boundary softness (m)")->capture_default_str();
  cmd->add_option("--bins", o.model.bins, "Boundary samples per plane")->capture_default_str();
  cmd->add_option("--tex-angles", o.model.tex_angles, "Texture texels in θ")->capture_default_str();
  cmd->add_option("--tex-rings", o.model.tex_rings, "Texture texels in r")->capture_default_str();
  cmd->add_option("--lr-geometry", o.lr_offset, "Adam step of offsets (m) and normals")
      ->capture_default_str();
  cmd->add_option("--lr-radii", o.lr_radii, "Adam step of the boundary radii (m)")->capture_default_str();
  cmd->add_option("--lr-texture", o.lr_texture, "Adam step of the texels")->capture_default_str();
  cmd->add_option("--area-prior", o.area_prior,
                  "Inward pull on the boundary, relative to its photometric gradient")
      ->capture_default_str();
  cmd->add_option(
         "--depth-softness", o.depth_softness,
         "Soft depth order of the rasterizer (m): plane crossings pull on the geometry; 0: hard order")
      ->capture_default_str();
  cmd->add_option("--multiview", o.multiview,
                  "Weight of the multi-view term on the geometry (frames warped through the planes); 0: off")
      ->capture_default_str();
  cmd->add_flag("--photometric-geometry", o.photometric_geometry,
                "After --align-iterations, the photometric fit also moves the planes' normals, offsets and "
                "centres (without an alignment it always does)");
  cmd->add_option("--multiview-partners", o.multiview_align.partners,
                  "Partner views per training view (most overlap x baseline)")
      ->capture_default_str();
  cmd->add_option("--multiview-blur", o.multiview_options.blur_px, "Its image blur (pixels)")
      ->capture_default_str();
  cmd->add_option("--align-iterations", o.multiview_align.iterations,
                  "Gauss-Newton iterations aligning the geometry by multi-view consistency before the "
                  "photometric fit; 0: none")
      ->capture_default_str();
  cmd->add_option("--multiview-edge-margin", o.multiview_options.edge_margin_px,
                  "Pixels within this distance of a plane edge (in either view) are left out of the "
                  "multi-view term")
      ->capture_default_str();
  cmd->add_option("--align-correlated-pixels", o.multiview_align.correlated_pixels,
                  "Pixels per independent residual in the alignment's likelihood: larger trusts the frames "
                  "less against the prior")
      ->capture_default_str();
  cmd->add_option("--align-prior-deg", o.multiview_align.prior_turn_deg,
                  "The alignment's prior on each plane's tilt (σ, degrees)")
      ->capture_default_str();
  cmd->add_option("--align-prior-shift", o.multiview_align.prior_shift,
                  "The alignment's prior on each plane's shift (σ, m)")
      ->capture_default_str();
  cmd->add_option("--multiview-robust-scale", o.multiview_options.robust_scale,
                  "σ² of the multi-view term's Cauchy loss (squared RGB distance): larger residuals "
                  "(occlusions, recesses, clutter) weigh little")
      ->capture_default_str();
  cmd->add_flag(
      "--mlp", o.mlp,
      "Boundary and colour as the MLPs f_b(θ), f_c(θ, r) on Fourier features, fitted to the initial "
      "samples, instead of the raw radii and texels");
  cmd->add_option("--mlp-fit-steps", o.mlp_fit.steps, "Adam steps fitting the MLPs before refinement")
      ->capture_default_str();
  cmd->add_option("--lr-mlp", o.lr_mlp, "AdamW step of the MLP weights")->capture_default_str();
  cmd->add_option("--mlp-boundary-freqs", o.mlp_shape.boundary_freqs, "Angle frequencies of f_b")
      ->capture_default_str();
  cmd->add_option("--mlp-colour-freqs", o.mlp_shape.colour_freqs, "Angle frequencies of f_c")
      ->capture_default_str();
  cmd->callback([a, &g] {
    a->refine.lr_normal = a->refine.lr_offset;
    const host::Scene scene = host::read_scene(a->scene, {});
    const Eigen::Matrix4d world_from_input = scene.alignment.world_from_input;
    const host::PlaneSet input = host::read_refine_planes(a->planes);
    host::PlaneSet aligned = host::transform_plane_set(input, world_from_input);
    std::optional<host::PlaneSet> truth;
    if (!a->gt.empty()) truth = host::transform_plane_set(host::read_refine_planes(a->gt), world_from_input);
    if (a->perturb) {
      if (!truth) truth = aligned;
      aligned = host::perturb_planes(aligned, a->perturbation);
    }
    vk::Context ctx(context_options(g));
    const host::RefineResult r = host::refine_planes(ctx, scene, aligned, a->refine, std::cout);
    std::filesystem::create_directories(a->out);
    const host::PlaneSet refined = host::textured_plane_set(aligned, r.refined);
    const Eigen::Matrix4d input_from_world = world_from_input.inverse();
    const host::PlaneSet out = host::transform_plane_set(refined, input_from_world);
    host::PlaneSet out_json = out;
    for (auto& p : out_json.planes) p.texture.reset();
    host::write_planes_json(a->out + "/planes.json", out_json);
    host::write_glb(a->out + "/planes.glb", out);
    write_comparison(ctx, a->out + "/compare.png", r, a->refine.tau);
    write_novel_view(ctx, a->out + "/novel_view.png", r, a->novel_width, a->refine.tau);
    nlohmann::json report = host::refine_report(r, a->refine);
    report["command"] = "refine";
    report["scene"] = a->scene;
    report["planes_in"] = a->planes;
    report["frame"] = "input world (the pose files' frame)";
    std::cout << "held-out PSNR " << r.psnr_before << " -> " << r.psnr_after << " dB (" << r.steps
              << " steps, best " << r.best_step << ")\n";
    if (truth) {
      const host::PlaneSet before = host::plane_set_from_params(aligned, r.initial);
      const auto eb = host::plane_set_errors(before, *truth), ea = host::plane_set_errors(refined, *truth);
      report["errors_before"] = errors_json(eb);
      report["errors_after"] = errors_json(ea);
      std::cout << "plane errors (" << ea.matched << " planes): normal " << eb.normal_deg << " -> "
                << ea.normal_deg << " deg, offset " << eb.offset_m << " -> " << ea.offset_m
                << " m, boundary IoU " << eb.boundary_iou << " -> " << ea.boundary_iou << " (area-weighted "
                << eb.boundary_iou_area_weighted << " -> " << ea.boundary_iou_area_weighted << ")\n"
                << "  area-weighted: normal " << eb.normal_deg_area_weighted << " -> "
                << ea.normal_deg_area_weighted << " deg, offset " << eb.offset_m_area_weighted << " -> "
                << ea.offset_m_area_weighted << " m\n";
    }
    if (!a->eval_gt.empty()) {
      // The paper's metrics of the planes before and after, each as a PlanarRecon plane mesh.
      const std::string before_ply = a->out + "/planes_mesh_before.ply",
                        after_ply = a->out + "/planes_mesh.ply";
      host::write_planarrecon_ply(
          before_ply,
          host::transform_plane_set(host::plane_set_from_params(aligned, r.initial), input_from_world));
      host::write_planarrecon_ply(after_ply, out_json);
      for (const auto& [key, path] : {std::pair{"before", before_ply}, std::pair{"after", after_ply}}) {
        const host::SceneEval e = host::evaluate_scene({key, path, a->eval_gt}, {});
        report[std::string("eval_") + key] = {{"fscore", e.geometry.fscore},
                                              {"precision", e.geometry.prec},
                                              {"recall", e.geometry.recall},
                                              {"chamfer", e.geometry.chamfer},
                                              {"voi", e.segmentation ? e.segmentation->voi : -1.0},
                                              {"ri", e.segmentation ? e.segmentation->ri : -1.0},
                                              {"sc", e.segmentation ? e.segmentation->sc : -1.0}};
        std::cout << "eval " << key << ": F-score " << e.geometry.fscore << ", chamfer " << e.geometry.chamfer
                  << " m, VOI " << (e.segmentation ? e.segmentation->voi : -1.0) << "\n";
      }
    }
    host::write_file_atomically(a->out + "/refine.json", report.dump(2) + "\n");
    std::cout << "wrote " << a->out
              << "/{planes.json, planes.glb, compare.png, novel_view.png, refine.json}\n";
    finish_profile(ctx, g);
  });
}

}  // namespace uniplane::cli
