#include "host/refine/refine_views.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <string>

#include "engine/util/error.h"

namespace uniplane::host {

ops::RasterCameras RefineViews::cameras(vk::Context& ctx, const std::vector<int>& which) const {
  std::vector<float> k, m;
  for (int v : which) {
    k.insert(k.end(), intrinsics.begin() + 4 * v, intrinsics.begin() + 4 * v + 4);
    m.insert(m.end(), poses.begin() + 16 * v, poses.begin() + 16 * v + 16);
  }
  const int64_t n = int64_t(which.size());
  return {Tensor::from(ctx, {n, 4}, k, "refine.intrinsics"), Tensor::from(ctx, {n, 4, 4}, m, "refine.poses"),
          height, width};
}

std::vector<float> RefineViews::images_of(const std::vector<int>& which) const {
  const size_t per = size_t(height * width * 3);
  std::vector<float> out;
  out.reserve(per * which.size());
  for (int v : which)
    out.insert(out.end(), images.begin() + std::ptrdiff_t(per * size_t(v)),
               images.begin() + std::ptrdiff_t(per * size_t(v + 1)));
  return out;
}

RefineViews load_refine_views(const Scene& scene, int count, int width) {
  if (scene.frames.empty()) throw Error(scene.root + ": the scene has no frame to refine against");
  if (width < 8 || count < 2)
    throw Error(scene.root + ": refinement needs at least 2 frames and a working width of 8 pixels or more");
  RefineViews v;
  v.width = std::min(width, scene.width);
  const double s = double(v.width) / double(scene.width);
  v.height = std::max<int64_t>(1, std::lround(double(scene.height) * s));
  const size_t n = std::min(size_t(count), scene.frames.size());
  for (size_t i = 0; i < n; ++i) {
    const int f = int(n == 1 ? 0 : i * (scene.frames.size() - 1) / (n - 1));
    if (!v.frames.empty() && v.frames.back() == f) continue;
    v.frames.push_back(f);
    const Frame& fr = scene.frames[size_t(f)];
    const double sx = double(v.width) / double(scene.width), sy = double(v.height) / double(scene.height);
    v.intrinsics.insert(v.intrinsics.end(),
                        {float(fr.K(0, 0) * sx), float(fr.K(1, 1) * sy), float((fr.K(0, 2) + 0.5) * sx - 0.5),
                         float((fr.K(1, 2) + 0.5) * sy - 0.5)});
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) v.poses.push_back(float(fr.pose(r, c)));
    cv::Mat img = scene.load_color(size_t(f)), small;
    cv::resize(img, small, cv::Size(int(v.width), int(v.height)), 0, 0, cv::INTER_AREA);
    for (int y = 0; y < small.rows; ++y)
      for (int x = 0; x < small.cols; ++x) {
        const auto& px = small.at<cv::Vec3b>(y, x);
        for (int j = 0; j < 3; ++j) v.images.push_back(float(px[j]) / 255.0f);
      }
  }
  return v;
}

}  // namespace uniplane::host
