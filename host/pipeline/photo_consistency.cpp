#include "host/pipeline/photo_consistency.h"

#include <algorithm>
#include <string>

#include "engine/util/error.h"
#include "host/fragments/backproject_view.h"

namespace uniplane::pipeline {

std::vector<float> photo_consistency_colours(const std::vector<float>& images, int views, int height,
                                             int width, int factor) {
  if (views < 1 || height < 1 || width < 1 || factor < 1 || height % factor != 0 || width % factor != 0)
    throw Error("photo_consistency_colours: the shrink factor " + std::to_string(factor) +
                " must divide the " + std::to_string(width) + "x" + std::to_string(height) + " images");
  const size_t pixels = size_t(height) * size_t(width);
  if (images.size() != size_t(views) * pixels * 3)
    throw Error("photo_consistency_colours: expected " + std::to_string(size_t(views) * pixels * 3) +
                " floats, got " + std::to_string(images.size()));
  const ImageStatistics st = image_statistics();
  const int h = height / factor, w = width / factor;
  std::vector<float> out(size_t(views) * size_t(h) * size_t(w) * 3);
  std::vector<double> rgb(pixels * 3);
  for (int v = 0; v < views; ++v) {
    const float* src = images.data() + size_t(v) * pixels * 3;
    double mean[3] = {0, 0, 0};
    for (size_t p = 0; p < pixels; ++p)
      for (int c = 0; c < 3; ++c) {
        rgb[3 * p + size_t(c)] = double(src[3 * p + size_t(c)]) * st.std[size_t(c)] + st.mean[size_t(c)];
        mean[c] += rgb[3 * p + size_t(c)];
      }
    // A black channel (a dark frame) keeps its colours unscaled rather than dividing by ~0.
    double gain[3];
    for (int c = 0; c < 3; ++c) gain[c] = 1.0 / std::max(mean[c] / double(pixels), 1e-3);
    const double area = 1.0 / double(factor * factor);
    float* dst = out.data() + size_t(v) * size_t(h) * size_t(w) * 3;
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x)
        for (int c = 0; c < 3; ++c) {
          double sum = 0;
          for (int dy = 0; dy < factor; ++dy)
            for (int dx = 0; dx < factor; ++dx)
              sum += rgb[3 * (size_t(y * factor + dy) * size_t(width) + size_t(x * factor + dx)) + size_t(c)];
          dst[3 * (size_t(y) * size_t(w) + size_t(x)) + size_t(c)] = float(sum * area * gain[c]);
        }
  }
  return out;
}

void add_photo_consistency(vk::Context& ctx, const FragmentInputs& in, const std::vector<int>& strides,
                           std::vector<volume_net::LevelImages>& levels) {
  if (levels.size() != strides.size()) throw Error("add_photo_consistency: one stride per level needed");
  const int views = int(in.images.dim(0)), height = int(in.images.dim(1)), width = int(in.images.dim(2));
  const std::vector<float> images = in.images.download<float>();
  for (size_t l = 0; l < levels.size(); ++l) {
    const int s = strides[l];
    const std::vector<float> colours = photo_consistency_colours(images, views, height, width, s);
    volume_net::LevelImages& li = levels[l];
    li.colour = Tensor::from(ctx, {views, height / s, width / s, 3}, colours, "photo_consistency.colour");
    li.colour_views.clear();
    for (const host::CameraView& cam : in.views) {
      Eigen::Matrix3d K = cam.K;
      K(0, 0) /= s;
      K(1, 1) /= s;
      K(0, 1) /= s;
      K(0, 2) = (K(0, 2) + 0.5) / s - 0.5;
      K(1, 2) = (K(1, 2) + 0.5) / s - 0.5;
      li.colour_views.push_back(host::backproject_view(K, cam.pose, 1.0));
    }
  }
}

}  // namespace uniplane::pipeline
