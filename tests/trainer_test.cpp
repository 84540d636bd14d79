// `uniplane train`'s parts: config and data-spec parsing (errors name the field, validation seeds outside
// the training range), the learning-rate schedule, synthetic samples (deterministic, augmentation moves
// poses, grid and planes together), and the training loop: a tiny run writes its curves, checkpoints and
// model, and a run stopped and resumed ends with the same bytes as the uninterrupted run.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/util/error.h"
#include "host/training/fragment_targets.h"
#include "host/training/synth_samples.h"
#include "host/training/train_config.h"
#include "host/training/trainer.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace tr = host::training;
namespace fs = std::filesystem;

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(TrainConfig, RoundTripsAndNamesBadFields) {
  tr::TrainConfig c = tr::TrainConfig::load("cpu");
  c.steps = 123;
  c.caps = {100, 200, 300};
  c.augment.max_yaw_deg = 30;
  c.loss.no_object_weight = 0.25f;
  const tr::TrainConfig back = tr::TrainConfig::from_json(c.to_json(), "round trip");
  EXPECT_EQ(back.to_json(), c.to_json());
  EXPECT_EQ(back.model.to_json(), pipeline::PipelineConfig::preset("cpu").to_json());

  EXPECT_NE(error_of([] {
              tr::TrainConfig::from_json({{"stepz", 3}}, "x.json");
            }).find("unknown field \"stepz\""),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tr::TrainConfig::from_json({{"loss", {{"dicee", 1}}}}, "x.json");
            }).find("x.json loss: unknown field \"dicee\""),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tr::TrainConfig::from_json({{"augment", {{"contrast", true}}}}, "x.json");
            }).find("\"contrast\" must be a number"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tr::TrainConfig::from_json({{"steps", 0}}, "x.json");
            }).find("\"steps\""),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tr::TrainConfig::from_json({{"lr", "fast"}}, "x.json");
            }).find("\"lr\" must be a number"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              tr::TrainConfig::from_json({{"caps", {1, 2}}}, "x.json");
            }).find("one entry per level"),
            std::string::npos);
  EXPECT_NE(
      error_of([] { tr::TrainConfig::load("/nonexistent/train.json"); }).find("/nonexistent/train.json"),
      std::string::npos);
}

TEST(DataSpec, ValidationSeedsStayOutOfTheTrainingRange) {
  tr::DataSpec d = tr::DataSpec::load("synth");
  EXPECT_EQ(d.val_scene_seeds().size(), size_t(d.val_scenes));
  EXPECT_EQ(d.val_scene_seeds()[0], d.val_seed);  // scene 0 of `uniplane synth --seed S` is S itself
  nlohmann::json j = d.to_json();
  j["train_seed"] = d.val_seed - 10;
  j["train_scenes"] = 100;
  const std::string e = error_of([&] { tr::DataSpec::from_json(j, "data.json"); });
  EXPECT_NE(e.find("data.json"), std::string::npos) << e;
  EXPECT_NE(e.find("never be trained on"), std::string::npos) << e;
  EXPECT_NE(error_of([] {
              tr::DataSpec::from_json({{"frames", 3}}, "d.json");
            }).find("unknown field \"frames\""),
            std::string::npos);
}

TEST(TrainConfig, LearningRateWarmsUpThenDecays) {
  tr::TrainConfig c;
  c.steps = 100;
  c.lr = 1e-3;
  c.warmup_steps = 9;
  c.final_lr_fraction = 0.1;
  EXPECT_NEAR(tr::learning_rate(c, 0), 1e-4, 1e-12);
  EXPECT_NEAR(tr::learning_rate(c, 8), 9e-4, 1e-12);
  EXPECT_NEAR(tr::learning_rate(c, 9), 1e-3, 1e-12);
  EXPECT_NEAR(tr::learning_rate(c, 100), 1e-4, 1e-12);
  double last = 1;
  for (int64_t s = 9; s <= 100; ++s) {
    EXPECT_LE(tr::learning_rate(c, s), last + 1e-15);
    last = tr::learning_rate(c, s);
  }
}

TEST(SynthSamples, TransformKeepsPointsOnTheirPlanes) {
  const host::synth::SynthScene scene = host::synth::generate_scene(11);
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  const double a = 0.7;
  T.topLeftCorner<2, 2>() << std::cos(a), -std::sin(a), std::sin(a), std::cos(a);
  T(0, 3) = 0.31;
  T(1, 3) = -1.7;
  const host::synth::SynthScene moved = tr::transform_scene(scene, T);
  ASSERT_EQ(moved.planes.size(), scene.planes.size());
  for (size_t k = 0; k < scene.planes.size(); ++k) {
    const auto& p = scene.planes[k];
    const auto& q = moved.planes[k];
    for (const auto& piece : p.pieces)
      for (const Eigen::Vector2d& ab : piece) {
        const Eigen::Vector3d x = (T * p.to_world(ab).homogeneous()).head<3>();
        EXPECT_NEAR(q.normal.dot(x) + q.offset, 0.0, 1e-9);
        EXPECT_NEAR((q.to_world(ab) - x).norm(), 0.0, 1e-9);
      }
  }
}

TEST(SynthSamples, JitterIsIdentityAtOneAndClamps) {
  std::vector<uint8_t> rgb = {10, 200, 30, 255, 0, 128, 7, 7, 7};
  std::vector<uint8_t> same = rgb;
  tr::jitter_colours(same, 1, 1, 1);
  EXPECT_EQ(same, rgb);
  std::vector<uint8_t> grey = rgb;
  tr::jitter_colours(grey, 1, 1, 0);  // saturation 0: every pixel grey
  for (size_t i = 0; i < grey.size(); i += 3) {
    EXPECT_NEAR(grey[i], grey[i + 1], 1);
    EXPECT_NEAR(grey[i], grey[i + 2], 1);
  }
  std::vector<uint8_t> bright = rgb;
  tr::jitter_colours(bright, 1.9, 1, 1);
  EXPECT_EQ(bright[3], 255);  // clamped, not wrapped
}

class Trainer : public test::VkTest {};

tr::SynthSampleOptions tiny_sample_options() {
  const pipeline::PipelineConfig m = tr::TrainConfig::load("tiny").model;
  tr::SynthSampleOptions o;
  o.fragments = m.fragments;
  o.width = int(m.backbone.width);
  o.height = int(m.backbone.height);
  o.scene_frames = 90;
  o.render.color_samples = 1;
  return o;
}

TEST_F(Trainer, SamplesAreDeterministicAndAugmentedConsistently) {
  const tr::SynthSampleOptions o = tiny_sample_options();
  const tr::FragmentSample a = tr::make_synth_sample(ctx(), o, 21, 5, 2);
  const tr::FragmentSample b = tr::make_synth_sample(ctx(), o, 21, 5, 2);
  ASSERT_EQ(a.fragments.size(), 2u);
  EXPECT_EQ(a.fragments[1].fragment_index, a.fragments[0].fragment_index + 1);
  EXPECT_EQ(a.fragments[0].pixels, b.fragments[0].pixels);
  EXPECT_EQ(a.fragments[0].grid.origin, b.fragments[0].grid.origin);
  EXPECT_EQ(a.augment, b.augment);
  EXPECT_FALSE(a.augment.isIdentity());

  // Without augmentation the same views sit where the generator put them; with it, the GT planes of the
  // augmented scene hold the fused surface of the augmented poses: most occupied finest voxels lie on a
  // plane (the targets find planes in both).
  tr::SynthSampleOptions plain = o;
  plain.augment.enabled = false;
  std::vector<double> fraction;
  for (const tr::SynthSampleOptions* opts : {static_cast<const tr::SynthSampleOptions*>(&plain), &o}) {
    const tr::FragmentSample s = tr::make_synth_sample(ctx(), *opts, 21, 5, 1);
    const tr::HostFragment& f = s.fragments[0];
    ASSERT_EQ(f.occupancy.size(), 3u);
    const auto& fine = f.occupancy.back();
    ASSERT_EQ(fine.stride, 1);
    ASSERT_GT(fine.coords.size(), 50u);
    tr::LevelVoxels finest{1, fine.coords};
    tr::FragmentTargetOptions to;
    to.max_distance_voxels = 1.0;
    const tr::FragmentTargets t = tr::fragment_targets(s.scene, f.grid, finest, {}, f.occupancy, to);
    size_t on_plane = 0;
    for (int32_t p : t.plane) on_plane += p >= 0;
    EXPECT_GE(t.num_planes, 2);
    fraction.push_back(double(on_plane) / double(t.plane.size()));
  }
  // The TSDF band at 16 cm voxels is thick, so about half its voxels lie within a voxel of a plane; a
  // transform applied to the poses but not to the planes (or the other way round) would leave almost none.
  EXPECT_GT(fraction[0], 0.4);
  EXPECT_GT(fraction[1], 0.4);
  EXPECT_NEAR(fraction[1], fraction[0], 0.15);
}

TEST_F(Trainer, SceneWithTooFewFragmentsIsNamed) {
  tr::SynthSampleOptions o = tiny_sample_options();
  o.scene_frames = 2;
  const std::string e = error_of([&] { tr::make_synth_sample(ctx(), o, 77, 1, 2); });
  EXPECT_NE(e.find("synthetic scene 77"), std::string::npos) << e;
}

std::string file_bytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

tr::TrainRunOptions run_options(const std::string& out, std::ostringstream& log,
                                std::vector<std::string>& messages) {
  tr::TrainRunOptions o;
  o.out = out;
  o.device.validation = true;
  o.device.on_message = [&messages](vk::MessageSeverity, std::string_view m) { messages.emplace_back(m); };
  o.log = &log;
  return o;
}

TEST_F(Trainer, TinyRunWritesCurvesAndResumesBitIdentically) {
  test::TempDir dir("train");
  tr::TrainConfig c = tr::TrainConfig::load("tiny");
  c.steps = 4;
  c.warmup_steps = 1;
  c.checkpoint_every = 2;
  c.validate_every = 0;
  c.log_every = 1;
  c.pair_fraction = 0;
  tr::DataSpec d = tr::DataSpec::load("synth");
  d.scene_frames = 90;
  d.val_scenes = 1;
  d.val_frames = 20;
  d.val_width = 64;
  d.val_height = 48;
  d.photos = false;
  std::vector<std::string> messages;

  std::ostringstream log_a;
  const tr::TrainSummary a = tr::train(c, d, run_options(dir.str("a"), log_a, messages));
  EXPECT_TRUE(a.finished);
  EXPECT_EQ(a.last_step, 4);
  for (const char* f :
       {"loss.csv", "loss.png", "val.csv", "val.png", "model.safetensors", "train_config.json",
        "checkpoints/step_00000002.safetensors", "checkpoints/step_00000004.safetensors"})
    EXPECT_TRUE(fs::exists(dir.path() / "a" / f)) << f;
  EXPECT_NE(log_a.str().find("step 4/4"), std::string::npos) << log_a.str();
  EXPECT_NE(log_a.str().find("validation at step 4"), std::string::npos) << log_a.str();

  // The same run stopped after step 2, then resumed: identical weights and curve.
  std::ostringstream log_b;
  tr::TrainRunOptions ob = run_options(dir.str("b"), log_b, messages);
  ob.stop_after_step = 2;
  const tr::TrainSummary b1 = tr::train(c, d, ob);
  EXPECT_FALSE(b1.finished);
  EXPECT_EQ(b1.last_step, 2);
  EXPECT_NE(error_of([&] { tr::train(c, d, ob); }).find("--resume"), std::string::npos);
  ob.stop_after_step = 0;
  ob.resume = true;
  const tr::TrainSummary b2 = tr::train(c, d, ob);
  EXPECT_TRUE(b2.finished);
  EXPECT_EQ(b2.first_step, 2);
  EXPECT_EQ(file_bytes(dir.str("a/checkpoints/step_00000004.safetensors")),
            file_bytes(dir.str("b/checkpoints/step_00000004.safetensors")));
  const auto csv_losses = [](const std::string& text) {  // every column but the step time
    std::vector<std::string> rows;
    std::stringstream ss(text);
    std::string line;
    while (std::getline(ss, line)) rows.push_back(line.substr(0, line.rfind(',')));
    return rows;
  };
  EXPECT_EQ(csv_losses(file_bytes(dir.str("a/loss.csv"))), csv_losses(file_bytes(dir.str("b/loss.csv"))));
  EXPECT_TRUE(messages.empty()) << messages.front();
}

TEST_F(Trainer, TrackingPairsTrainWithTrackQueries) {
  test::TempDir dir("pairs");
  tr::TrainConfig c = tr::TrainConfig::load("tiny");
  c.steps = 2;
  c.pair_fraction = 1.0;
  tr::DataSpec d = tr::DataSpec::load("synth");
  d.scene_frames = 120;
  d.val_scenes = 0;
  d.photos = false;
  std::vector<std::string> messages;
  std::ostringstream log;
  const tr::TrainSummary s = tr::train(c, d, run_options(dir.str("run"), log, messages));
  EXPECT_TRUE(s.finished);
  // Every step a pair: the second fragment saw the first's matched planes as track queries.
  EXPECT_EQ(log.str().find(" 0 tracks"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find(" tracks"), std::string::npos) << log.str();
  EXPECT_TRUE(messages.empty()) << messages.front();
}

}  // namespace
}  // namespace uniplane
