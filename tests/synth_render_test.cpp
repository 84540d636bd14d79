// synth/render + synth/finish on the GPU against the double-precision reference (tests/reference/
// synth_render.h) on generated scenes, odd image sizes and camera-path poses with fixed seeds: plane ids
// exact except within 1e-4 m of a piece edge or a 1e-4 m depth tie, depth to 2e-6 relative, RGB within
// 3/255 on 99% of pixels (shadow and edge pixels flip), with and without supersampling and shadows. The
// renderer's shaders are the host's (host/shaders/host_shaders.h), not the engine's: a context without the
// host's registry refuses them by name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <memory>
#include <string>

#include "engine/vk/pipeline_cache.h"
#include "host/shaders/host_shaders.h"
#include "host/synth/camera_path.h"
#include "host/synth/frame_look.h"
#include "host/synth/gpu_renderer.h"
#include "host/synth/scene_generator.h"
#include "tests/reference/synth_render.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using namespace host::synth;

class SynthRender : public test::VkTest {};

struct Case {
  uint64_t seed;
  int frame, width, height, samples;
  bool shadows;
};

TEST_F(SynthRender, DepthIdsAndColourMatchTheReference) {
  const Case cases[] = {{3, 0, 45, 33, 1, true}, {11, 40, 37, 29, 4, true}, {23, 75, 41, 31, 4, false}};
  for (const Case& c : cases) {
    SCOPED_TRACE("seed " + std::to_string(c.seed));
    SceneOptions so;
    so.texture_size = 64;
    const SynthScene scene = generate_scene(c.seed, so);
    const auto poses = camera_path(scene, c.frame + 1, c.seed);
    const Eigen::Matrix4d& pose = poses.back();
    const Eigen::Matrix3d K = scannet_like_K(c.width, c.height);
    FrameLook look = frame_looks(c.frame + 1, 30, c.seed).back();
    SynthRenderer renderer(ctx(), scene, RenderSettings{c.samples, c.shadows});
    const RenderedFrame gpu = renderer.render(pose, K, c.width, c.height, look);
    const auto ref = ref::synth_depth_ids(scene, pose, K, c.width, c.height);
    ASSERT_EQ(gpu.depth.size(), ref.depth.size());
    int id_flips = 0, compared = 0;
    double worst_depth = 0;
    for (size_t i = 0; i < ref.depth.size(); ++i) {
      const bool ambiguous = ref.edge_margin[i] < 1e-4 || ref.depth_gap[i] < 1e-4;
      if (gpu.ids[i] != ref.ids[i]) {
        EXPECT_TRUE(ambiguous) << "pixel " << i << ": gpu " << gpu.ids[i] << " ref " << ref.ids[i];
        ++id_flips;
        continue;
      }
      if (ref.ids[i] < 0) {
        EXPECT_EQ(gpu.depth[i], 0.f);
        continue;
      }
      ++compared;
      worst_depth = std::max(worst_depth, std::abs(gpu.depth[i] - ref.depth[i]) / ref.depth[i]);
    }
    EXPECT_LT(worst_depth, 2e-6);
    EXPECT_GT(compared, c.width * c.height * 9 / 10);
    EXPECT_LE(id_flips, c.width * c.height / 100);

    const auto rgb = ref::synth_rgb(scene, pose, K, c.width, c.height, c.samples, c.shadows, look);
    int off = 0;
    double mean = 0;
    for (size_t i = 0; i < rgb.size(); ++i) {
      const int d = std::abs(int(rgb[i]) - int(gpu.rgb[i]));
      off += d > 3;
      mean += d / double(rgb.size());
    }
    std::cout << "seed " << c.seed << ": " << compared << " pixels compared, worst relative depth error "
              << worst_depth << ", " << id_flips << " id flips at edges, " << off << " of " << rgb.size()
              << " RGB values off by more than 3, mean |diff| " << mean << "\n";
    EXPECT_LE(off, int(rgb.size()) / 100);
    EXPECT_LT(mean, 0.5);
  }
}

TEST_F(SynthRender, CameraResponseChangesOnlyWhatItShould) {
  SceneOptions so;
  so.texture_size = 32;
  const SynthScene scene = generate_scene(2, so);
  const Eigen::Matrix4d pose = camera_path(scene, 1, 2).front();
  const Eigen::Matrix3d K = scannet_like_K(33, 25);
  SynthRenderer r(ctx(), scene, RenderSettings{1, false});
  FrameLook plain;
  plain.noise = 0;
  plain.blur = 0;
  const auto a = r.render(pose, K, 33, 25, plain);
  FrameLook brighter = plain;
  brighter.exposure = 1.5f;
  const auto b = r.render(pose, K, 33, 25, brighter);
  EXPECT_EQ(a.depth, b.depth);
  EXPECT_EQ(a.ids, b.ids);
  long sum_a = 0, sum_b = 0;
  for (size_t i = 0; i < a.rgb.size(); ++i) sum_a += a.rgb[i], sum_b += b.rgb[i];
  EXPECT_GT(sum_b, sum_a + long(a.rgb.size()) * 5);
  // Same look, same bytes; another noise seed, other bytes.
  EXPECT_EQ(r.render(pose, K, 33, 25, plain).rgb, a.rgb);
  FrameLook noisy = plain;
  noisy.noise = 0.02f;
  noisy.noise_seed = 99;
  EXPECT_NE(r.render(pose, K, 33, 25, noisy).rgb, a.rgb);
}

TEST_F(SynthRender, ItsShadersAreTheHostsNotTheEngines) {
  const auto engine = vk::shader_names();
  EXPECT_EQ(std::find(engine.begin(), engine.end(), "synth/render"), engine.end());
  const auto both = vk::shader_names({&host::host_shaders()});
  EXPECT_NE(std::find(both.begin(), both.end(), "synth/render"), both.end());
  EXPECT_NE(std::find(both.begin(), both.end(), "synth/finish"), both.end());
  EXPECT_NE(std::find(both.begin(), both.end(), "basic/copy"), both.end());
  EXPECT_EQ(vk::find_shader_in("synth/render", {&host::host_shaders()}).registry, &host::host_shaders());

  auto with_host = test::TestDevice::get().make_context({});  // the test device adds the host's
  vk::ContextOptions o;
  auto bare = std::make_unique<vk::Context>(test::TestDevice::get().external(), o);
  try {
    bare->pipelines().get("synth/render");
    FAIL() << "a context without the host's registry found synth/render";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("no embedded shader named 'synth/render'"), std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(with_host->pipelines().get("synth/finish", vk::SpecConstants().set(0, 64)));
}

}  // namespace
}  // namespace uniplane
