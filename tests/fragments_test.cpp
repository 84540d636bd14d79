// Keyframes and fragments (host/fragments) on scripted trajectories: the > 15° / > 0.10 m rule at its
// boundaries, groups of 9 keyframes, PlanarRecon's restart quirk and dropped tail, and the 96³ @ 4 cm
// fragment volume placed as PlanarRecon's RandomTransformSpace places it (research/planarrecon.md §1),
// checked against a hand computation.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>

#include "engine/util/error.h"
#include "host/fragments/fragment_config.h"
#include "host/fragments/fragments.h"
#include "host/fragments/keyframes.h"
#include "host/fragments/scene_summary.h"
#include "host/io/scene_reader.h"
#include "tests/support/scene_fixtures.h"

namespace uniplane {
namespace {

using host::CameraView;
using host::FragmentConfig;

constexpr double kDeg = std::numbers::pi / 180;

CameraView view(const Eigen::Matrix4d& pose) {
  CameraView v;
  v.pose = pose;
  v.K << 50, 0, 31.5, 0, 50, 23.5, 0, 0, 1;
  v.width = 64;
  v.height = 48;
  return v;
}

std::vector<size_t> keyframes_of(const std::vector<Eigen::Matrix4d>& poses, FragmentConfig config = {}) {
  config.first_frame_after_fragment_is_keyframe = false;
  host::KeyframeSelector s(config);
  std::vector<size_t> out;
  for (size_t i = 0; i < poses.size(); ++i)
    if (s.offer(poses[i])) out.push_back(i);
  return out;
}

TEST(Keyframes, DistanceRuleIsStrictlyMoreThanTenCentimetres) {
  // 3 cm per frame: 9 cm is not enough, 12 cm is.
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 13; ++i) poses.push_back(test::level_camera({0.03 * i, 0, 1.5}, 0));
  EXPECT_EQ(keyframes_of(poses), (std::vector<size_t>{0, 4, 8, 12}));
  // At the threshold itself.
  const auto a = test::level_camera({0, 0, 1.5}, 0);
  EXPECT_EQ(keyframes_of({a, test::level_camera({0.0999, 0, 1.5}, 0)}).size(), 1u);
  EXPECT_EQ(keyframes_of({a, test::level_camera({0.1001, 0, 1.5}, 0)}).size(), 2u);
  // Distance is the 3-D distance between centres (a move straight up counts).
  EXPECT_EQ(keyframes_of({a, test::level_camera({0, 0.06, 1.58}, 0)}).size(), 2u);
}

TEST(Keyframes, AngleRuleIsStrictlyMoreThanFifteenDegreesOfTheOpticalAxis) {
  // 4° of yaw per frame on the spot: 12° is not enough, 16° is.
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 9; ++i) poses.push_back(test::level_camera({1, 1, 1.5}, 4.0 * kDeg * i));
  EXPECT_EQ(keyframes_of(poses), (std::vector<size_t>{0, 4, 8}));
  const auto a = test::level_camera({1, 1, 1.5}, 0);
  EXPECT_EQ(keyframes_of({a, test::level_camera({1, 1, 1.5}, 14.9 * kDeg)}).size(), 1u);
  EXPECT_EQ(keyframes_of({a, test::level_camera({1, 1, 1.5}, 15.1 * kDeg)}).size(), 2u);
  // Rolling about the optical axis does not move the axis: never a keyframe.
  Eigen::Matrix4d rolled = a;
  rolled.topLeftCorner<3, 3>() =
      a.topLeftCorner<3, 3>() * Eigen::AngleAxisd(40 * kDeg, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_EQ(keyframes_of({a, rolled}).size(), 1u);
  // Pitching the axis by 16° is a keyframe.
  Eigen::Matrix4d pitched = a;
  pitched.topLeftCorner<3, 3>() =
      a.topLeftCorner<3, 3>() * Eigen::AngleAxisd(16 * kDeg, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_EQ(keyframes_of({a, pitched}).size(), 2u);
  EXPECT_NEAR(host::optical_axis_angle_deg(a, pitched), 16.0, 1e-9);
}

TEST(Keyframes, ThresholdsComeFromTheConfig) {
  FragmentConfig c;
  c.keyframe_min_distance_m = 0.05;
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 5; ++i) poses.push_back(test::level_camera({0.03 * i, 0, 1.5}, 0));
  EXPECT_EQ(keyframes_of(poses, c), (std::vector<size_t>{0, 2, 4}));
}

// A walk of 3 cm per frame: a keyframe every 4th frame, 9 per fragment.
std::vector<CameraView> straight_walk(int frames) {
  std::vector<CameraView> views;
  for (int i = 0; i < frames; ++i) views.push_back(view(test::level_camera({0.03 * i, 0, 1.5}, 0)));
  return views;
}

TEST(Fragments, NineKeyframesEachAndThePartialTailDropped) {
  FragmentConfig c;
  c.first_frame_after_fragment_is_keyframe = false;
  const auto plan = host::plan_fragments(straight_walk(4 * 20 + 1), c);  // 21 keyframes
  ASSERT_EQ(plan.keyframes.size(), 21u);
  ASSERT_EQ(plan.fragments.size(), 2u);
  EXPECT_EQ(plan.dropped_keyframes, 3u);
  for (int f = 0; f < 2; ++f) {
    ASSERT_EQ(plan.fragments[size_t(f)].frames.size(), 9u);
    EXPECT_FALSE(plan.fragments[size_t(f)].partial);
    for (size_t k = 0; k < 9; ++k) EXPECT_EQ(plan.fragments[size_t(f)].frames[k], 4 * (9 * size_t(f) + k));
  }
  c.keep_partial_tail = true;
  const auto kept = host::plan_fragments(straight_walk(81), c);
  ASSERT_EQ(kept.fragments.size(), 3u);
  EXPECT_TRUE(kept.fragments[2].partial);
  EXPECT_EQ(kept.fragments[2].frames.size(), 3u);
  EXPECT_EQ(kept.dropped_keyframes, 0u);
}

TEST(Fragments, PlanarReconStartsEachFragmentWithTheNextFrame) {
  // With the quirk on (PlanarRecon's count == 0 branch), the frame right after a fragment's 9th
  // keyframe is a keyframe although it moved only 3 cm.
  const auto plan = host::plan_fragments(straight_walk(60), FragmentConfig{});
  ASSERT_GE(plan.fragments.size(), 1u);
  EXPECT_EQ(plan.fragments[0].frames.back(), 32u);
  ASSERT_GT(plan.keyframes.size(), 9u);
  EXPECT_EQ(plan.keyframes[9], 33u);
  EXPECT_EQ(plan.keyframes[10], 37u);
}

TEST(FragmentVolume, PlacedAsPlanarReconPlacesIt) {
  // One camera at (1, 2, 1.5) looking along +x; its image x axis is world −y. Frustum at 3 m:
  // x in [1, 4]; y = 2 − (u − 31.5)·3/50 over u in [0, 64]: [0.05, 3.89]. Centre (2.5, 1.97, −0.2) is
  // (62.5, 49.25, −5) voxels; snapped to multiples of 8: x round(7.8125) = 8 → 64, y round(6.156) = 6
  // → 48, z floor(−0.625) = −1 → −8. Origin = centre − 48 in x, y: (16, 0, −8) voxels.
  const FragmentConfig c;
  const CameraView v = view(test::level_camera({1, 2, 1.5}, 0));
  const auto b = host::frustum_union({v}, c.frustum_depth_m);
  EXPECT_NEAR(b.min.x(), 1.0, 1e-12);
  EXPECT_NEAR(b.max.x(), 4.0, 1e-12);
  EXPECT_NEAR(b.min.y(), 0.05, 1e-12);
  EXPECT_NEAR(b.max.y(), 3.89, 1e-12);
  const auto p = host::place_fragment_volume(b, c);
  EXPECT_EQ(p.origin_voxels, Eigen::Vector3i(16, 0, -8));
  EXPECT_LT((p.origin_m - Eigen::Vector3d(0.64, 0.0, -0.32)).norm(), 1e-12);

  // x, y round half to even (torch.round): a centre of exactly 2.5 snaps is 2 snaps, 3.5 is 4.
  FragmentConfig half;
  half.voxel_size_m = 0.5;                                                        // binary-exact
  const auto even = host::place_fragment_volume({{0, 0, 0}, {20, 28, 1}}, half);  // centre 10 m, 14 m
  EXPECT_EQ(even.origin_voxels.x(), 16 - 48);
  EXPECT_EQ(even.origin_voxels.y(), 32 - 48);
  // The grid origin shifts everything; volume dims come from the config.
  FragmentConfig moved;
  moved.grid_origin_m = {0.32, 0, 0};
  EXPECT_EQ(host::place_fragment_volume(b, moved).origin_voxels.x(), 8);
}

TEST(FragmentVolume, FragmentsCarryTheirVolume) {
  const auto plan = host::plan_fragments(straight_walk(60), FragmentConfig{});
  ASSERT_FALSE(plan.fragments.empty());
  const auto& f = plan.fragments[0];
  EXPECT_EQ(f.volume_voxels, (std::array<int, 3>{96, 96, 96}));
  EXPECT_DOUBLE_EQ(f.voxel_size_m, 0.04);
  std::vector<CameraView> views;
  for (size_t i : f.frames) views.push_back(straight_walk(60)[i]);
  const auto b = host::frustum_union(views, 3.0);
  const auto p = host::place_fragment_volume(b, FragmentConfig{});
  EXPECT_EQ(f.volume.origin_voxels, p.origin_voxels);
  // Every camera of the fragment lies inside its 3.84 m cube.
  for (const auto& v : views) {
    const Eigen::Vector3d rel = v.pose.topRightCorner<3, 1>() - f.volume.origin_m;
    EXPECT_TRUE((rel.array() >= 0).all() && (rel.array() < 3.84).all()) << rel.transpose();
  }
}

TEST(FragmentConfigFile, RoundTripAndFieldErrors) {
  FragmentConfig c;
  c.views_per_fragment = 5;
  c.volume_voxels = {48, 64, 96};
  nlohmann::json j = c;
  FragmentConfig back = j.get<FragmentConfig>();
  EXPECT_EQ(back.views_per_fragment, 5);
  EXPECT_EQ(back.volume_voxels[1], 64);
  auto error = [](const nlohmann::json& j) {
    try {
      FragmentConfig x = j.get<FragmentConfig>();
      host::validate(x);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(error({{"views_per_frag", 3}}).find("unknown field 'views_per_frag'"), std::string::npos);
  EXPECT_NE(error({{"voxel_size_m", "big"}}).find("'voxel_size_m' has the wrong type"), std::string::npos);
  EXPECT_NE(error({{"volume_voxels", {90, 96, 96}}}).find("multiples of snap_voxels"), std::string::npos);
  EXPECT_NE(error({{"keyframe_min_angle_deg", 0}}).find("keyframe_min_angle_deg"), std::string::npos);
}

// What `uniplane info` prints for a 7-Scenes folder walked at 3 cm per frame: 11 keyframes, one fragment.
TEST(SceneSummary, NamesLayoutFramesKUpKeyframesAndFragments) {
  test::TempDir dir("summary");
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 40; ++i) poses.push_back(test::level_camera({0.03 * i, 0, 1.5}, 0));
  test::write_seven_scenes(dir.path(), poses);
  host::SceneReadOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  const auto scene = host::read_scene(dir.str(), o);
  const FragmentConfig c;
  const auto text = host::describe_scene(scene, host::plan_fragments(host::camera_views(scene), c), c);
  for (const char* part : {"layout:     7scenes (detected)", "frames:     40 (0 skipped)", "fx 50.00",
                           "cx 31.50", "camera-intrinsics.txt)", "from --up option", "keyframes:  11",
                           "000000 000004", "fragments:  1 of 9 keyframes", "(2 trailing keyframes in none)",
                           "0: frames 000000 .. 000032", "96x96x96"})
    EXPECT_NE(text.find(part), std::string::npos) << "'" << part << "' not in:\n" << text;
}

}  // namespace
}  // namespace uniplane
