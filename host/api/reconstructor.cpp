// The library API (include/uniplane/reconstructor.h) over the inference path reconstruct_scene runs:
// FragmentPlanner cuts the stream into fragments as plan_fragments cuts a video, image_fragment_inputs
// prepares them as scene_fragment_inputs does, and PlaneDetector runs them and keeps the plane map.
#include "uniplane/reconstructor.h"

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <map>
#include <optional>

#include "engine/nn/checkpoint.h"
#include "engine/vk/context.h"
#include "engine/vk/device_setup.h"
#include "host/api/frame_checks.h"
#include "host/api/queue_sync.h"
#include "host/fragments/fragment_planner.h"
#include "host/io/surface_samples.h"
#include "host/io/world_alignment.h"
#include "host/pipeline/default_weights.h"
#include "host/pipeline/image_fragment_inputs.h"
#include "host/pipeline/pipeline_model.h"
#include "host/pipeline/plane_detector.h"

namespace uniplane {

using api::checked_intrinsics;
using api::checked_pose;
using api::frame_name;

struct DeviceRequirements::Impl {
  explicit Impl(VkPhysicalDevice p) : setup(p) {}
  vk::DeviceSetup setup;
};
DeviceRequirements::DeviceRequirements(VkPhysicalDevice physical) {
  if (!physical) throw Error("DeviceRequirements: the VkPhysicalDevice is null");
  impl_ = std::make_unique<Impl>(physical);
}
DeviceRequirements::~DeviceRequirements() = default;
const std::vector<const char*>& DeviceRequirements::extensions() const {
  return impl_->setup.extensions();
}
const std::vector<std::string>& DeviceRequirements::extension_names() const {
  return impl_->setup.extension_names();
}
const VkPhysicalDeviceFeatures2* DeviceRequirements::features() const {
  return impl_->setup.features();
}

std::string bundled_model_path() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path installed = fs::path(UNIPLANE_INSTALL_MODELS_DIR) / pipeline::kBundledModelName;
  if (fs::is_regular_file(installed, ec)) return installed.string();
  return pipeline::default_weights_path();
}

namespace {

// A keyframe waiting for its fragment: the image and camera as given (the caller's frame).
struct PendingKeyframe {
  cv::Mat rgb;
  Eigen::Matrix4d pose;
  Eigen::Matrix3d K;
};

std::unique_ptr<pipeline::PipelineModel> make_model(vk::Context& ctx, const ReconstructorOptions& o,
                                                    std::string& weights) {
  std::unique_ptr<pipeline::PipelineModel> model;
  if (!o.random_weights_preset.empty()) {
    model =
        std::make_unique<pipeline::PipelineModel>(pipeline::PipelineConfig::preset(o.random_weights_preset));
    model->materialize(ctx, o.seed);
    return model;
  }
  weights = o.weights.empty() ? bundled_model_path() : o.weights;
  if (weights.empty())
    throw Error("Reconstructor: no weights given and no bundled model (looked in " +
                std::string(UNIPLANE_INSTALL_MODELS_DIR) + " and beside the source tree)");
  const nn::CheckpointInfo info = nn::read_checkpoint_info(weights);
  if (info.config.empty())
    throw Error(weights + ": no \"config\" in the checkpoint's metadata (not a pipeline checkpoint)");
  model =
      std::make_unique<pipeline::PipelineModel>(pipeline::PipelineConfig::from_json(info.config, weights));
  model->materialize(ctx, o.seed);
  model->load(weights);
  return model;
}

Vector3 v3(const Eigen::Vector3d& v) {
  return {v.x(), v.y(), v.z()};
}

Plane to_api(const host::Plane& p) {
  Plane out;
  out.id = p.id;
  out.normal = v3(p.normal);
  out.offset = p.offset;
  out.centroid = v3(p.centroid());
  out.area_m2 = p.area();
  out.score = p.score;
  for (const Eigen::Vector3d& v : p.vertices) out.vertices.push_back(v3(v));
  for (const Eigen::Vector3i& f : p.faces) out.faces.push_back({f.x(), f.y(), f.z()});
  for (const auto& loop : p.polygons) {
    out.outlines.emplace_back();
    for (const Eigen::Vector3d& v : loop) out.outlines.back().push_back(v3(v));
  }
  out.fragments = p.fragments;
  return out;
}

host::SceneReadOptions alignment_options(const WorldFrame& w) {
  host::SceneReadOptions o;
  if (w.up) o.up = Eigen::Vector3d((*w.up)[0], (*w.up)[1], (*w.up)[2]);
  o.use_gravity_file = false;
  o.assumed_camera_height_m = w.camera_height_m;
  switch (w.floor) {
    case WorldFrame::Floor::automatic:
    case WorldFrame::Floor::depth:
      o.floor = host::FloorMode::depth;
      break;
    case WorldFrame::Floor::camera_height:
      o.floor = host::FloorMode::camera_height;
      break;
    case WorldFrame::Floor::given:
      o.floor = host::FloorMode::keep;
      break;
  }
  return o;
}

}  // namespace

struct Reconstructor::Impl {
  ReconstructorOptions options;
  std::unique_ptr<vk::Context> ctx;
  bool adopted = false;
  std::unique_ptr<api::QueueSync> sync;
  std::unique_ptr<pipeline::PipelineModel> model;
  std::string weights;  // the checkpoint loaded; empty with random weights
  host::FragmentConfig fragments;
  std::optional<host::FragmentPlanner> planner;
  std::optional<pipeline::PlaneDetector> detector;

  size_t frames = 0, keyframes = 0, fragments_cut = 0, fragments_run = 0;
  int width = 0, height = 0;                  // the first frame's image size
  std::map<size_t, PendingKeyframe> pending;  // keyframes of the unfinished fragment
  std::vector<Eigen::Matrix4d> poses_before;  // every pose until the alignment is fixed
  std::vector<host::SurfaceSample> samples;   // keyframe depth until then (caller's frame)
  std::optional<Eigen::Matrix4d> engine_from_input;

  void init(const ReconstructorOptions& o) {
    options = o;
    if (o.min_plane_voxels < 3) throw Error("ReconstructorOptions::min_plane_voxels must be >= 3");
    if (o.world.up) {
      const Eigen::Vector3d up((*o.world.up)[0], (*o.world.up)[1], (*o.world.up)[2]);
      if (!up.allFinite() || up.norm() < 1e-9) throw Error("WorldFrame::up must be finite and non-zero");
    }
    if (!std::isfinite(o.world.camera_height_m) || !std::isfinite(o.world.floor_height_m))
      throw Error("WorldFrame: camera_height_m and floor_height_m must be finite");
    sync = std::make_unique<api::QueueSync>(*ctx);
    model = make_model(*ctx, o, weights);
    fragments =
        o.fragment_config.empty() ? model->config().fragments : host::load_fragment_config(o.fragment_config);
    planner.emplace(fragments);
    pipeline::DetectorOptions d;
    d.map.grid_origin_m =
        Eigen::Vector3d(fragments.grid_origin_m[0], fragments.grid_origin_m[1], fragments.grid_origin_m[2]);
    d.seed = o.seed;
    d.tracking = o.tracking;
    detector.emplace(*ctx, *model, d);
  }

  host::PlaneMapExportOptions export_options() const {
    host::PlaneMapExportOptions e;
    e.min_voxels = options.min_plane_voxels;
    if (engine_from_input) e.output_from_map = engine_from_input->inverse();
    return e;
  }

  std::vector<Plane> map_planes() const {
    std::vector<Plane> out;
    for (const host::Plane& p : detector->map().to_plane_set(export_options()).planes)
      out.push_back(to_api(p));
    return out;
  }

  void fix_alignment() {
    if (engine_from_input) return;
    host::WorldAlignment a = host::compute_world_alignment(
        poses_before, !samples.empty(), [&] { return samples; }, "", false, alignment_options(options.world));
    if (options.world.floor == WorldFrame::Floor::given)
      a.world_from_input(2, 3) -= options.world.floor_height_m;
    engine_from_input = a.world_from_input;
    poses_before.clear();
    poses_before.shrink_to_fit();
    samples.clear();
    samples.shrink_to_fit();
  }

  // Runs the fragment of these keyframes (at least 2; fewer are dropped as reconstruct_scene skips them).
  void run_fragment(const std::vector<size_t>& frame_numbers) {
    const int index = int(fragments_cut++);
    if (frame_numbers.size() < 2) {
      for (size_t f : frame_numbers) pending.erase(f);
      return;
    }
    fix_alignment();
    std::vector<cv::Mat> images;
    std::vector<host::CameraView> views;
    for (size_t f : frame_numbers) {
      const PendingKeyframe& k = pending.at(f);
      Eigen::Matrix4d pose = *engine_from_input * k.pose;
      pose.row(3) << 0, 0, 0, 1;
      images.push_back(k.rgb);
      views.push_back({pose, k.K, width, height});
    }
    const host::Fragment fragment = host::make_fragment(index, frame_numbers, views, fragments);
    const int w = int(model->config().backbone.width), h = int(model->config().backbone.height);
    const pipeline::FragmentDetection d =
        detector->add_fragment(index, pipeline::image_fragment_inputs(*ctx, fragment, images, views, w, h));
    for (size_t f : frame_numbers) pending.erase(f);
    ++fragments_run;
    if (options.on_fragment) {
      const std::vector<Plane> map = map_planes();
      FragmentReport r;
      r.fragment = index;
      r.keyframes = frame_numbers;
      r.voxels = d.voxels;
      r.keys = d.keys;
      r.planes_found = d.planes;
      r.planes_tracked = d.tracked;
      r.ms = d.ms;
      r.map = &map;
      options.on_fragment(r);
    }
  }

  // The frame's colour image as 8-bit RGB, copied out of the app's buffer (after the waits) or host memory.
  cv::Mat frame_rgb(const Frame& f, const std::string& what, const GpuSync& gs) {
    const bool host = f.image.pixels != nullptr, buffer = f.buffer.buffer != VK_NULL_HANDLE;
    if (host == buffer)
      throw Error(what + ": set exactly one of Frame::image (host memory) and Frame::buffer (a VkBuffer)");
    const int w = host ? f.image.width : f.buffer.width, h = host ? f.image.height : f.buffer.height;
    const PixelFormat format = host ? f.image.format : f.buffer.format;
    if (w <= 0 || h <= 0)
      throw Error(what + ": the image size must be positive, it is " + std::to_string(w) + "x" +
                  std::to_string(h));
    if (width > 0 && (w != width || h != height))
      throw Error(what + ": the image is " + std::to_string(w) + "x" + std::to_string(h) +
                  ", the first frame's was " + std::to_string(width) + "x" + std::to_string(height) +
                  " (every frame must have the same size)");
    const size_t pitch = api::row_pitch(w, host ? f.image.row_bytes : f.buffer.row_bytes, format, what);
    if (host) {
      sync->wait(gs.wait);
      return api::rgb_copy(f.image.pixels, w, h, pitch, format);
    }
    if (!adopted)
      throw Error(what + ": a VkBuffer frame needs the app's device (Reconstructor(AppDevice, ...))");
    const size_t bytes = size_t(h - 1) * pitch + size_t(w) * api::bytes_per_pixel(format);
    const std::vector<uint8_t> copy = sync->read_buffer(f.buffer.buffer, f.buffer.offset, bytes, gs.wait);
    return api::rgb_copy(copy.data(), w, h, pitch, format);
  }

  bool add_frame(const Frame& f, const GpuSync& gs) {
    const std::string what = frame_name(frames);
    api::check_sync(*ctx, adopted, gs);
    const Eigen::Matrix4d pose = checked_pose(f.camera_to_world, what);
    const Eigen::Matrix3d K = checked_intrinsics(f.K, what);
    cv::Mat depth;
    if (f.depth) depth = api::depth_copy(*f.depth, 4.0, what);
    cv::Mat rgb = frame_rgb(f, what, gs);  // the last check; nothing has changed yet

    if (width == 0) width = rgb.cols, height = rgb.rows;
    const size_t number = frames++;
    if (!engine_from_input) poses_before.push_back(pose);
    host::FragmentPlanner::Offer offer = planner->offer(number, pose);
    if (offer.keyframe) {
      ++keyframes;
      pending[number] = {std::move(rgb), pose, K};
      if (!depth.empty() && !engine_from_input) {
        const auto s = host::sample_surfaces(depth, checked_intrinsics(f.depth->K, what), pose);
        samples.insert(samples.end(), s.begin(), s.end());
      }
    }
    if (!offer.completed.empty()) run_fragment(offer.completed);
    sync->signal(gs.signal);
    return offer.keyframe;
  }

  void finish(const GpuSync& gs) {
    api::check_sync(*ctx, adopted, gs);
    sync->wait(gs.wait);
    const std::vector<size_t> tail = planner->take_tail();
    if (!tail.empty()) run_fragment(tail);
    if (frames > 0) fix_alignment();
    sync->signal(gs.signal);
  }
};

Reconstructor::Reconstructor(const ReconstructorOptions& options) : impl_(std::make_unique<Impl>()) {
  vk::ContextOptions co;
  co.device = options.device;
  co.validation = options.validation;
  co.pipeline_cache_dir = options.pipeline_cache_dir;
  impl_->ctx = std::make_unique<vk::Context>(co);
  impl_->init(options);
}

Reconstructor::Reconstructor(const AppDevice& device, const ReconstructorOptions& options)
    : impl_(std::make_unique<Impl>()) {
  vk::ExternalDevice ext;
  ext.instance = device.instance;
  ext.physical_device = device.physical_device;
  ext.device = device.device;
  ext.queue_family = device.queue_family;
  ext.queue_index = device.queue_index;
  ext.instance_debug_utils = device.instance_debug_utils;
  ext.device_extensions = device.device_extensions;
  ext.enabled_features = device.enabled_features;
  if (!device.instance) throw Error("AppDevice: the VkInstance is null");
  vk::ContextOptions co;
  co.pipeline_cache_dir = options.pipeline_cache_dir;
  impl_->ctx = std::make_unique<vk::Context>(ext, co);
  impl_->adopted = true;
  impl_->init(options);
}

// Impl's members go in reverse order: the detector and the model before the context that made them.
Reconstructor::~Reconstructor() = default;
Reconstructor::Reconstructor(Reconstructor&&) noexcept = default;
Reconstructor& Reconstructor::operator=(Reconstructor&&) noexcept = default;

bool Reconstructor::add_frame(const Frame& frame, const GpuSync& sync) {
  return impl_->add_frame(frame, sync);
}
void Reconstructor::finish(const GpuSync& sync) {
  impl_->finish(sync);
}
std::vector<Plane> Reconstructor::planes() const {
  return impl_->map_planes();
}
size_t Reconstructor::frames() const {
  return impl_->frames;
}
size_t Reconstructor::keyframes() const {
  return impl_->keyframes;
}
size_t Reconstructor::fragments() const {
  return impl_->fragments_run;
}
std::optional<Matrix4> Reconstructor::engine_from_world() const {
  if (!impl_->engine_from_input) return std::nullopt;
  return api::from_eigen(*impl_->engine_from_input);
}
const std::string& Reconstructor::weights() const {
  return impl_->weights;
}
std::array<int, 2> Reconstructor::network_image_size() const {
  return {int(impl_->model->config().backbone.width), int(impl_->model->config().backbone.height)};
}

}  // namespace uniplane
