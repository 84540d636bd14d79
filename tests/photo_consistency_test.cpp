// The photo-consistency input of the levels (host/pipeline/photo_consistency.h, PipelineConfig::
// photo_consistency):
//  - the gain-normalised, area-shrunk colours against a double reference on random images (3 views,
//    odd sizes, factors 1 and 4), each view's channel means equal to 1, and the same colours after a
//    per-view change of exposure and white balance;
//  - the config: 6 more input channels per level, written to JSON only when on, a non-boolean refused;
//  - a tiny rendered fragment through the pipeline: the last 6 columns of the finest and coarsest level
//    inputs against a double reference of the colours' mean and std over the views (projection,
//    bilinear sample, the shrunk image's K), and a backward that reaches the backbone.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <nlohmann/json.hpp>

#include <cmath>
#include <random>
#include <vector>

#include "engine/nn/functional_losses.h"
#include "engine/vk/recorder.h"
#include "host/pipeline/photo_consistency.h"
#include "host/pipeline/pipeline.h"
#include "host/pipeline/synth_fragment.h"
#include "tests/support/test_device.h"
#include "tests/support/tiny_training.h"

namespace uniplane {
namespace {

class PhotoConsistency : public test::VkTest {};

// Normalised images (x = (rgb − mean) / std) of random RGB in [0.05, 1].
std::vector<float> random_images(int views, int h, int w, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(0.05f, 1.0f);
  const pipeline::ImageStatistics st = pipeline::image_statistics();
  std::vector<float> x(size_t(views) * size_t(h) * size_t(w) * 3);
  for (size_t i = 0; i < x.size(); ++i) x[i] = (u(rng) - st.mean[i % 3]) / st.std[i % 3];
  return x;
}

// The double reference: rgb = x·std + mean, divided by the view's channel mean, box-averaged s x s.
std::vector<double> reference_colours(const std::vector<float>& x, int views, int h, int w, int s) {
  const pipeline::ImageStatistics st = pipeline::image_statistics();
  const auto rgb = [&](int v, int y, int xx, int c) {
    return double(x[((size_t(v) * size_t(h) + size_t(y)) * size_t(w) + size_t(xx)) * 3 + size_t(c)]) *
               double(st.std[size_t(c)]) +
           double(st.mean[size_t(c)]);
  };
  std::vector<double> out;
  for (int v = 0; v < views; ++v) {
    double mean[3] = {0, 0, 0};
    for (int y = 0; y < h; ++y)
      for (int xx = 0; xx < w; ++xx)
        for (int c = 0; c < 3; ++c) mean[c] += rgb(v, y, xx, c) / (h * w);
    for (int y = 0; y < h / s; ++y)
      for (int xx = 0; xx < w / s; ++xx)
        for (int c = 0; c < 3; ++c) {
          double sum = 0;
          for (int dy = 0; dy < s; ++dy)
            for (int dx = 0; dx < s; ++dx) sum += rgb(v, y * s + dy, xx * s + dx, c);
          out.push_back(sum / (s * s) / mean[c]);
        }
  }
  return out;
}

TEST(PhotoConsistencyColours, MatchTheReferenceAndIgnoreExposure) {
  const int views = 3, h = 12, w = 20;
  const std::vector<float> x = random_images(views, h, w, 3);
  for (int s : {1, 4}) {
    const std::vector<float> got = pipeline::photo_consistency_colours(x, views, h, w, s);
    const std::vector<double> want = reference_colours(x, views, h, w, s);
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < got.size(); ++i) ASSERT_NEAR(got[i], want[i], 1e-5 * std::abs(want[i])) << i;
    for (int v = 0; v < views; ++v)
      for (int c = 0; c < 3; ++c) {
        double m = 0;
        const size_t n = size_t(h / s) * size_t(w / s);
        for (size_t p = 0; p < n; ++p) m += got[(size_t(v) * n + p) * 3 + size_t(c)];
        EXPECT_NEAR(m / double(n), 1.0, 1e-5) << "view " << v << " channel " << c;
      }
  }
  // View 1 brighter in red, darker in green, as a camera's exposure and white balance change.
  const pipeline::ImageStatistics st = pipeline::image_statistics();
  const double gain[3] = {1.25, 0.8, 1.1};
  std::vector<float> y = x;
  const size_t per_view = size_t(h) * size_t(w) * 3;
  for (size_t i = per_view; i < 2 * per_view; ++i) {
    const size_t c = i % 3;
    const double rgb = double(x[i]) * st.std[c] + st.mean[c];
    y[i] = float((rgb * gain[c] - st.mean[c]) / st.std[c]);
  }
  const std::vector<float> a = pipeline::photo_consistency_colours(x, views, h, w, 4);
  const std::vector<float> b = pipeline::photo_consistency_colours(y, views, h, w, 4);
  for (size_t i = 0; i < a.size(); ++i) ASSERT_NEAR(a[i], b[i], 1e-5) << i;

  EXPECT_THROW(pipeline::photo_consistency_colours(x, views, h, w, 3), Error);  // 3 does not divide 20
  EXPECT_THROW(pipeline::photo_consistency_colours(x, views + 1, h, w, 1), Error);
}

TEST(PhotoConsistencyConfig, AddsSixInputChannelsPerLevel) {
  const pipeline::PipelineConfig plain = pipeline::PipelineConfig::preset("tiny");
  EXPECT_FALSE(plain.photo_consistency);
  EXPECT_FALSE(plain.to_json().contains("photo_consistency"));
  const pipeline::PipelineConfig on =
      pipeline::PipelineConfig::from_json({{"preset", "tiny"}, {"photo_consistency", true}}, "test");
  ASSERT_TRUE(on.photo_consistency);
  ASSERT_EQ(on.volume.input_channels.size(), plain.volume.input_channels.size());
  for (size_t l = 0; l < on.volume.input_channels.size(); ++l)
    EXPECT_EQ(on.volume.input_channels[l], plain.volume.input_channels[l] + 6) << "level " << l;
  const nlohmann::json j = on.to_json();
  EXPECT_EQ(j.at("photo_consistency"), true);
  EXPECT_EQ(pipeline::PipelineConfig::from_json(j, "round trip").volume.input_channels,
            on.volume.input_channels);
  // The plain network's volume with the cue on: its input channels are 6 short.
  nlohmann::json mismatched = plain.to_json();
  mismatched["photo_consistency"] = true;
  EXPECT_THROW(pipeline::PipelineConfig::from_json(mismatched, "test"), Error);
  try {
    pipeline::PipelineConfig::from_json({{"preset", "tiny"}, {"photo_consistency", 1}}, "cfg.json");
    FAIL() << "a number was taken for photo_consistency";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("photo_consistency"), std::string::npos) << e.what();
  }
}

// Bilinear sample of (h, w, 3) colours at (u, v), the sample clamped to the texel-centre span.
Eigen::Vector3d sample(const std::vector<float>& img, int h, int w, double u, double v) {
  u = std::clamp(u, 0.0, double(w - 1));
  v = std::clamp(v, 0.0, double(h - 1));
  const int x0 = std::min(int(std::floor(u)), w - 2), y0 = std::min(int(std::floor(v)), h - 2);
  const double fx = u - x0, fy = v - y0;
  Eigen::Vector3d out = Eigen::Vector3d::Zero();
  for (int dy = 0; dy < 2; ++dy)
    for (int dx = 0; dx < 2; ++dx) {
      const double wt = (dx ? fx : 1 - fx) * (dy ? fy : 1 - fy);
      for (int c = 0; c < 3; ++c)
        out[c] += wt * img[(size_t(y0 + dy) * size_t(w) + size_t(x0 + dx)) * 3 + size_t(c)];
    }
  return out;
}

TEST_F(PhotoConsistency, LevelInputsCarryTheColoursMeanAndStdOverTheViews) {
  pipeline::SynthFragmentOptions so = pipeline::SynthFragmentOptions::tiny();
  const pipeline::FragmentInputs in = pipeline::synth_fragment(ctx(), so).inputs;
  pipeline::PipelineConfig config = pipeline::PipelineConfig::preset("tiny");
  config.photo_consistency = true;
  config.volume.input_channels =
      pipeline::level_input_channels(config.backbone, config.volume, config.photo_consistency);
  pipeline::PipelineModel model(config);
  model.materialize(ctx(), 7);
  nn::Tape tape(ctx());
  tape.track(model.arena());
  const pipeline::FragmentOutputs y =
      pipeline::run_fragment(ctx(), model, in, test::teacher_forced_tiny_run(), &tape);

  const int views = int(in.images.dim(0)), h = int(in.images.dim(1)), w = int(in.images.dim(2));
  const std::vector<float> images = in.images.download<float>();
  const auto& strides = config.coarse_to_fine.strides;
  for (size_t l : {size_t(0), strides.size() - 1}) {
    const auto& level = y.levels[l];
    const int s = strides[l];
    ASSERT_GT(level.voxels.size(), 0) << "level " << l;
    ASSERT_EQ(level.input.dim(1), config.volume.input_channels[l]);
    const std::vector<double> colours = reference_colours(images, views, h, w, s);
    const int hs = h / s, ws = w / s;
    const std::vector<int32_t> coords = level.voxels.coords.download<int32_t>();
    const std::vector<float> input = level.input.download<float>();
    const int64_t cols = level.input.dim(1);
    int checked = 0;
    for (int64_t i = 0; i < level.voxels.size(); i += 7) {
      const Eigen::Vector3d p =
          Eigen::Vector3d(in.grid.origin[0], in.grid.origin[1], in.grid.origin[2]) +
          (Eigen::Vector3d(coords[size_t(4 * i)], coords[size_t(4 * i + 1)], coords[size_t(4 * i + 2)]) +
           Eigen::Vector3d::Constant(0.5 * (s - 1))) *
              in.grid.voxel_size;
      Eigen::Vector3d sum = Eigen::Vector3d::Zero(), sum2 = Eigen::Vector3d::Zero();
      int n = 0;
      for (int v = 0; v < views; ++v) {
        const Eigen::Vector3d q = (in.views[size_t(v)].pose.inverse() * p.homogeneous()).head<3>();
        if (q.z() <= 0) continue;
        const Eigen::Matrix3d& K = in.views[size_t(v)].K;
        const double u = (K(0, 0) * q.x() / q.z() + K(0, 1) * q.y() / q.z() + K(0, 2) + 0.5) / s - 0.5;
        const double vv = (K(1, 1) * q.y() / q.z() + K(1, 2) + 0.5) / s - 0.5;
        if (u < -0.5 || vv < -0.5 || u > ws - 0.5 || vv > hs - 0.5) continue;
        const std::vector<float> view(colours.begin() + ptrdiff_t(v) * hs * ws * 3,
                                      colours.begin() + ptrdiff_t(v + 1) * hs * ws * 3);
        const Eigen::Vector3d c = sample(view, hs, ws, u, vv);
        sum += c;
        sum2 += c.cwiseProduct(c);
        ++n;
      }
      for (int c = 0; c < 3; ++c) {
        const double mean = n ? sum[c] / n : 0;
        const double sd = n ? std::sqrt(std::max(sum2[c] / n - mean * mean, 0.0) + 1e-6) : 0;
        const size_t row = size_t(i * cols);
        EXPECT_NEAR(input[row + size_t(cols - 6 + c)], mean, 2e-4) << "level " << l << " voxel " << i;
        EXPECT_NEAR(input[row + size_t(cols - 3 + c)], sd, 2e-3) << "level " << l << " voxel " << i;
      }
      checked += n > 0;
    }
    EXPECT_GT(checked, 3) << "level " << l << ": too few voxels seen by a view to test";
  }

  // The colours take no gradient; the backbone still gets its own through the rest of the input.
  {
    vk::Recorder rec(ctx());
    model.zero_grad(rec);
    const Tensor target = Tensor::from(ctx(), y.levels.back().output.logits.shape(),
                                       std::vector<float>(size_t(y.levels.back().voxels.size()), 1.0f));
    tape.backward(rec, nn::bce_with_logits_loss(rec, &tape, y.levels.back().output.logits, target));
    rec.submit_and_wait();
  }
  double backbone = 0;
  for (nn::Parameter* p : model.parameters())
    if (p->name.rfind("backbone2d.", 0) == 0)
      for (float g : p->grad.download<float>()) {
        ASSERT_TRUE(std::isfinite(g)) << p->name;
        backbone += std::abs(g);
      }
  EXPECT_GT(backbone, 0);
}

}  // namespace
}  // namespace uniplane
