#include "host/gt/depth_fusion.h"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/recorder.h"

namespace uniplane::host {

namespace {

ops::TsdfView view_of(const Frame& f) {
  ops::TsdfView v;
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) v.K[size_t(r * 3 + c)] = f.K_depth(r, c);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) v.camera_to_world[size_t(r * 4 + c)] = f.pose(r, c);
  return v;
}

ops::TsdfGrid bounds_grid(const Scene& scene, const std::vector<int>& frames, const DepthFusionOptions& o) {
  std::array<std::vector<double>, 3> coords;
  constexpr int kStride = 8;  // every 8th pixel in each direction is plenty for bounds
  for (int i : frames) {
    const cv::Mat depth = scene.load_depth(size_t(i), o.max_depth);
    const Frame& f = scene.frames[size_t(i)];
    const Eigen::Matrix3d Kinv = f.K_depth.inverse();
    for (int y = 0; y < depth.rows; y += kStride)
      for (int x = 0; x < depth.cols; x += kStride) {
        const float d = depth.at<float>(y, x);
        if (!(d > 0)) continue;
        const Eigen::Vector3d c = double(d) * (Kinv * Eigen::Vector3d(x, y, 1));
        const Eigen::Vector3d w = f.pose.block<3, 3>(0, 0) * c + f.pose.block<3, 1>(0, 3);
        for (int k = 0; k < 3; ++k) coords[size_t(k)].push_back(w[k]);
      }
  }
  if (coords[0].empty())
    throw Error(scene.root + ": no valid depth in the fused frames (within " + std::to_string(o.max_depth) +
                " m)");
  ops::TsdfGrid g;
  g.voxel_size = o.voxel_size;
  const double margin = o.truncation + 2 * o.voxel_size;
  for (int k = 0; k < 3; ++k) {
    auto& c = coords[size_t(k)];
    const size_t lo_i = size_t(o.bounds_quantile * double(c.size() - 1));
    const size_t hi_i = c.size() - 1 - lo_i;
    std::nth_element(c.begin(), c.begin() + long(lo_i), c.end());
    const double lo = c[lo_i];
    std::nth_element(c.begin(), c.begin() + long(hi_i), c.end());
    const double hi = c[hi_i];
    g.origin[size_t(k)] = std::floor((lo - margin) / o.voxel_size) * o.voxel_size;
    g.dims[size_t(k)] = int64_t(std::ceil((hi + margin - g.origin[size_t(k)]) / o.voxel_size)) + 1;
  }
  if (g.voxel_count() > o.max_voxels) {
    std::ostringstream s;
    s << scene.root << ": the TSDF volume would be " << g.dims[0] << " x " << g.dims[1] << " x " << g.dims[2]
      << " voxels of " << o.voxel_size << " m, over the limit of " << o.max_voxels
      << "; use a larger voxel size";
    throw Error(s.str());
  }
  return g;
}

}  // namespace

ops::TsdfOptions tsdf_options(const DepthFusionOptions& o) {
  ops::TsdfOptions t;
  t.truncation = o.truncation;
  t.behind_truncation = std::min(o.truncation, o.behind_voxels * o.voxel_size);
  t.behind_dropoff = o.behind_dropoff;
  t.color = o.color;
  return t;
}

std::vector<uint32_t> color_on_depth_pixels(const Scene& scene, size_t i) {
  const cv::Mat rgb = scene.load_color(i);
  const Frame& f = scene.frames[i];
  const int W = scene.depth_width, H = scene.depth_height;
  if (rgb.cols == W && rgb.rows == H && f.K == f.K_depth && rgb.isContinuous())
    return ops::pack_rgb8(rgb.ptr<uint8_t>(), size_t(W) * size_t(H));
  // Depth pixel -> colour pixel: K K_depth⁻¹ (u, v, 1), the same ray for a shared camera centre.
  const Eigen::Matrix3d M = f.K * f.K_depth.inverse();
  std::vector<uint32_t> out(size_t(W) * size_t(H), 0u);
  for (int v = 0; v < H; ++v)
    for (int u = 0; u < W; ++u) {
      const Eigen::Vector3d q = M * Eigen::Vector3d(u, v, 1);
      const long x = std::lround(q.x() / q.z()), y = std::lround(q.y() / q.z());
      if (x < 0 || y < 0 || x >= rgb.cols || y >= rgb.rows) continue;
      const cv::Vec3b c = rgb.at<cv::Vec3b>(int(y), int(x));
      out[size_t(v) * size_t(W) + size_t(u)] =
          uint32_t(c[0]) | (uint32_t(c[1]) << 8) | (uint32_t(c[2]) << 16);
    }
  return out;
}

std::vector<int> fused_frames(const Scene& scene, const DepthFusionOptions& options) {
  std::vector<int> frames;
  for (size_t i = 0; i < scene.frames.size(); i += size_t(std::max(1, options.frame_step)))
    frames.push_back(int(i));
  return frames;
}

ops::TsdfHostVolume fuse_depth(vk::Context& ctx, const Scene& scene, const DepthFusionOptions& o,
                               const FusionProgress& progress) {
  if (!(o.voxel_size > 0) || !(o.truncation > 0) || !(o.max_depth > 0) || o.frame_step < 1 ||
      !(o.behind_voxels > 0))
    throw Error(
        "TSDF fusion: voxel size, truncation, maximum depth and behind_voxels must be > 0, the frame step >= "
        "1");
  if (!scene.has_depth()) throw Error(scene.root + ": the scene has no depth images; plane GT needs RGB-D");
  const std::vector<int> frames = fused_frames(scene, o);
  if (frames.empty()) throw Error(scene.root + ": the scene has no frames");
  const ops::TsdfGrid grid = bounds_grid(scene, frames, o);
  ops::TsdfVolume volume(ctx, grid, tsdf_options(o));
  vk::Recorder rec(ctx);
  volume.reset(rec);
  std::vector<Tensor> batch;  // depth (and colour) tensors alive until their submission completed
  int pending = 0;            // frames recorded since the last submission
  for (size_t n = 0; n < frames.size(); ++n) {
    const int i = frames[n];
    cv::Mat depth = scene.load_depth(size_t(i), o.max_depth);
    if (!depth.isContinuous()) depth = depth.clone();
    const std::span<const float> data(depth.ptr<float>(), size_t(depth.total()));
    Tensor depth_t = Tensor::from(ctx, {depth.rows, depth.cols}, data, "depth");
    Tensor color_t;
    if (o.color)
      color_t = Tensor::from(ctx, {depth.rows, depth.cols}, color_on_depth_pixels(scene, size_t(i)), "color");
    volume.integrate(rec, depth_t, view_of(scene.frames[size_t(i)]), color_t);
    batch.push_back(std::move(depth_t));
    if (color_t.defined()) batch.push_back(std::move(color_t));
    ++pending;
    if (pending >= std::max(1, o.frames_per_submit) || n + 1 == frames.size()) {
      rec.submit_and_wait();
      pending = 0;
      batch.clear();
      if (progress) progress(n + 1, frames.size());
    }
  }
  return volume.download();
}

}  // namespace uniplane::host
