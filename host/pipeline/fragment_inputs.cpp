#include "host/pipeline/fragment_inputs.h"

#include <opencv2/imgproc.hpp>

#include <string>

#include "engine/util/error.h"
#include "host/fragments/fragment_occupancy.h"
#include "host/io/image_files.h"
#include "host/pipeline/image_fragment_inputs.h"

namespace uniplane::pipeline {

ImageStatistics image_statistics() {
  return {{0.485f, 0.456f, 0.406f}, {0.229f, 0.224f, 0.225f}};
}

Eigen::Matrix3d resized_intrinsics(const Eigen::Matrix3d& K, int from_w, int from_h, int to_w, int to_h) {
  if (from_w <= 0 || from_h <= 0 || to_w <= 0 || to_h <= 0)
    throw Error("resized_intrinsics: image sizes must be positive");
  Eigen::Matrix3d s = K;
  s.row(0) *= double(to_w) / double(from_w);
  s.row(1) *= double(to_h) / double(from_h);
  return s;
}

void append_normalised(const cv::Mat& rgb, int width, int height, std::vector<float>& out) {
  if (rgb.type() != CV_8UC3) throw Error("append_normalised: the image must be 8-bit RGB (CV_8UC3)");
  if (width <= 0 || height <= 0) throw Error("append_normalised: the target size must be positive");
  cv::Mat resized = rgb;
  if (rgb.cols != width || rgb.rows != height) {
    const bool shrink = width <= rgb.cols && height <= rgb.rows;
    cv::resize(rgb, resized, cv::Size(width, height), 0, 0, shrink ? cv::INTER_AREA : cv::INTER_LINEAR);
  }
  const ImageStatistics s = image_statistics();
  out.reserve(out.size() + size_t(width) * size_t(height) * 3);
  for (int y = 0; y < height; ++y) {
    const uint8_t* row = resized.ptr<uint8_t>(y);
    for (int x = 0; x < 3 * width; ++x)
      out.push_back((float(row[x]) / 255.0f - s.mean[size_t(x % 3)]) / s.std[size_t(x % 3)]);
  }
}

FragmentInputs image_fragment_inputs(vk::Context& ctx, const host::Fragment& fragment,
                                     const std::vector<cv::Mat>& images,
                                     const std::vector<host::CameraView>& views, int width, int height) {
  if (images.empty() || images.size() != views.size())
    throw Error("fragment " + std::to_string(fragment.id) + ": " + std::to_string(images.size()) +
                " images for " + std::to_string(views.size()) + " views (need one per view, at least one)");
  FragmentInputs in;
  in.grid = host::fragment_grid(fragment);
  std::vector<float> pixels;
  for (size_t k = 0; k < images.size(); ++k) {
    const host::CameraView& v = views[k];
    if (images[k].cols != v.width || images[k].rows != v.height)
      throw Error("fragment " + std::to_string(fragment.id) + ", view " + std::to_string(k) +
                  ": the image is " + std::to_string(images[k].cols) + "x" + std::to_string(images[k].rows) +
                  ", its camera " + std::to_string(v.width) + "x" + std::to_string(v.height));
    append_normalised(images[k], width, height, pixels);
    in.views.push_back({v.pose, resized_intrinsics(v.K, v.width, v.height, width, height), width, height});
  }
  in.images = Tensor::from(ctx, {int64_t(in.views.size()), height, width, 3}, pixels, "fragment_images");
  return in;
}

FragmentInputs scene_fragment_inputs(vk::Context& ctx, const host::Scene& scene,
                                     const host::Fragment& fragment, int width, int height) {
  if (fragment.frames.empty())
    throw Error("scene_fragment_inputs: fragment " + std::to_string(fragment.id) + " has no keyframes");
  std::vector<cv::Mat> images;
  std::vector<host::CameraView> views;
  for (size_t i : fragment.frames) {
    if (i >= scene.frames.size())
      throw Error("scene_fragment_inputs: fragment " + std::to_string(fragment.id) + " names frame " +
                  std::to_string(i) + " of a " + std::to_string(scene.frames.size()) + "-frame scene");
    const host::Frame& f = scene.frames[i];
    images.push_back(host::read_color_image(f.color_path, scene.width, scene.height));
    views.push_back({f.pose, f.K, scene.width, scene.height});
  }
  return image_fragment_inputs(ctx, fragment, images, views, width, height);
}

}  // namespace uniplane::pipeline
