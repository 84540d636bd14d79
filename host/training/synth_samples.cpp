#include "host/training/synth_samples.h"

#include <Eigen/Geometry>
#include <opencv2/core.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "engine/util/error.h"
#include "host/fragments/fragment_occupancy.h"
#include "host/fragments/fragments.h"
#include "host/pipeline/synth_fragment.h"
#include "host/synth/camera_path.h"
#include "host/synth/frame_look.h"
#include "host/synth/synth_rng.h"

namespace uniplane::host::training {

namespace {

Eigen::Matrix4d augment_transform(synth::Rng& rng, const AugmentOptions& a) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  if (!a.enabled) return T;
  const double yaw = rng.uniform(-a.max_yaw_deg, a.max_yaw_deg) * std::numbers::pi / 180.0;
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T(0, 3) = rng.uniform(-a.max_shift_m, a.max_shift_m);
  T(1, 3) = rng.uniform(-a.max_shift_m, a.max_shift_m);
  return T;
}

}  // namespace

synth::SynthScene transform_scene(const synth::SynthScene& scene, const Eigen::Matrix4d& T) {
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = T.topRightCorner<3, 1>();
  synth::SynthScene s = scene;
  for (synth::SynthPlane& p : s.planes) {
    p.normal = R * p.normal;
    p.origin = R * p.origin + t;
    p.u_axis = R * p.u_axis;
    p.v_axis = R * p.v_axis;
    p.offset = -p.normal.dot(p.origin);
  }
  for (synth::PointLight& l : s.lights) l.position = R * l.position + t;
  const Eigen::Matrix2d R2 = R.topLeftCorner<2, 2>();
  const double yaw = std::atan2(R(1, 0), R(0, 0));
  for (Eigen::Vector2d& v : s.footprint) v = R2 * v + t.head<2>();
  for (synth::Obstacle& o : s.obstacles) {
    o.centre = R2 * o.centre + t.head<2>();
    o.yaw += yaw;
  }
  return s;
}

void jitter_colours(std::vector<uint8_t>& rgb, double gain, double contrast, double saturation) {
  const size_t n = rgb.size() / 3;
  if (n == 0) return;
  double mean = 0;
  for (size_t i = 0; i < n; ++i) mean += 0.299 * rgb[3 * i] + 0.587 * rgb[3 * i + 1] + 0.114 * rgb[3 * i + 2];
  mean = gain * mean / double(n);
  for (size_t i = 0; i < n; ++i) {
    double c[3];
    for (int k = 0; k < 3; ++k) c[k] = gain * rgb[3 * i + size_t(k)];
    const double grey = 0.299 * c[0] + 0.587 * c[1] + 0.114 * c[2];
    for (int k = 0; k < 3; ++k) {
      double v = grey + saturation * (c[k] - grey);
      v = mean + contrast * (v - mean);
      rgb[3 * i + size_t(k)] = uint8_t(std::clamp(std::nearbyint(v), 0.0, 255.0));
    }
  }
}

FragmentSample make_synth_sample(vk::Context& ctx, const SynthSampleOptions& o, uint64_t scene_seed,
                                 uint64_t sample_seed, int count, int min_count) {
  const std::string name = "synthetic scene " + std::to_string(scene_seed);
  if (count < 1) throw Error(name + ": a sample needs at least one fragment");
  const synth::SynthScene scene = synth::generate_scene(scene_seed, o.scene);
  const auto poses = synth::camera_path(scene, o.scene_frames, scene_seed);
  const auto looks = synth::frame_looks(o.scene_frames, 30.0, scene_seed);
  const Eigen::Matrix3d K = synth::scannet_like_K(o.width, o.height);

  synth::Rng rng(sample_seed);
  FragmentSample s;
  s.scene_seed = scene_seed;
  s.sample_seed = sample_seed;
  s.augment = augment_transform(rng, o.augment);
  std::vector<CameraView> views;
  for (const Eigen::Matrix4d& pose : poses) views.push_back({s.augment * pose, K, o.width, o.height});
  const FragmentPlan plan = plan_fragments(views, o.fragments);
  if (min_count < 1 || min_count > count) min_count = count;
  if (int(plan.fragments.size()) < min_count)
    throw Error(name + ": its " + std::to_string(o.scene_frames) + "-frame camera path gives " +
                std::to_string(plan.fragments.size()) + " fragments (" +
                std::to_string(plan.keyframes.size()) + " keyframes), a sample needs " +
                std::to_string(min_count));
  count = std::min(count, int(plan.fragments.size()));
  const int first = rng.integer(0, int(plan.fragments.size()) - count);
  const double gain = o.augment.enabled ? rng.uniform(1 - o.augment.brightness, 1 + o.augment.brightness) : 1;
  const double contrast = o.augment.enabled ? rng.uniform(1 - o.augment.contrast, 1 + o.augment.contrast) : 1;
  const double saturation =
      o.augment.enabled ? rng.uniform(1 - o.augment.saturation, 1 + o.augment.saturation) : 1;

  synth::SynthRenderer renderer(ctx, scene, o.render);
  for (int f = first; f < first + count; ++f) {
    const Fragment& fragment = plan.fragments[size_t(f)];
    HostFragment h;
    h.fragment_index = f;
    h.grid = fragment_grid(fragment);
    std::vector<std::vector<float>> depths;
    for (size_t i : fragment.frames) {
      synth::RenderedFrame r = renderer.render(poses[i], K, o.width, o.height, looks[i]);
      jitter_colours(r.rgb, gain, contrast, saturation);
      const cv::Mat rgb(r.height, r.width, CV_8UC3, r.rgb.data());
      pipeline::append_normalised(rgb, o.width, o.height, h.pixels);
      h.views.push_back(views[i]);
      depths.push_back(std::move(r.depth));
    }
    if (!o.occupancy_strides.empty())
      h.occupancy = pipeline::fuse_rendered_truth(ctx, h.views, std::move(depths), h.grid,
                                                  o.occupancy_strides, o.max_truth_depth_m);
    s.fragments.push_back(std::move(h));
  }
  s.scene = transform_scene(scene, s.augment);
  return s;
}

FragmentSample make_real_sample(vk::Context& ctx, const SynthSampleOptions& o, const TrainableScene& scene,
                                uint64_t sample_seed) {
  synth::Rng rng(sample_seed);
  const size_t pick = scene.fragments.at(size_t(rng.integer(0, int(scene.fragments.size()) - 1)));
  const Fragment& fragment = scene.plan.plan.fragments.at(pick);
  FragmentOccupancyOptions occ;
  occ.strides = o.occupancy_strides;
  if (std::find(occ.strides.begin(), occ.strides.end(), 1) == occ.strides.end()) occ.strides.push_back(1);
  const RealFragmentSample r =
      real_fragment_sample(ctx, scene.plan.scene, fragment, scene.gt, o.width, o.height, occ);
  FragmentSample s;
  s.sample_seed = sample_seed;
  s.mesh_gt = std::make_shared<const PlaneMeshGT>(scene.gt);
  s.real_scene = scene.plan.scene.root;
  HostFragment h;
  h.fragment_index = int(pick);
  h.pixels = r.inputs.images.download<float>();
  h.views = r.inputs.views;
  h.grid = r.inputs.grid;
  h.occupancy = r.inputs.occupancy;
  s.fragments.push_back(std::move(h));
  return s;
}

pipeline::FragmentInputs upload_fragment(vk::Context& ctx, const HostFragment& f) {
  if (f.views.empty()) throw Error("upload_fragment: a fragment without views");
  const int64_t w = f.views[0].width, h = f.views[0].height;
  if (f.pixels.size() != f.views.size() * size_t(w * h * 3))
    throw Error("upload_fragment: " + std::to_string(f.pixels.size()) + " pixel values for " +
                std::to_string(f.views.size()) + " views of " + std::to_string(w) + "x" + std::to_string(h));
  pipeline::FragmentInputs in;
  in.images = Tensor::from(ctx, {int64_t(f.views.size()), h, w, 3}, f.pixels, "fragment_images");
  in.views = f.views;
  in.grid = f.grid;
  in.occupancy = f.occupancy;
  return in;
}

}  // namespace uniplane::host::training
