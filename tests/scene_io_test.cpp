// The scene readers (host/io) on fixtures written into a temp dir: ScanNet in both namings (with its
// -inf poses), 7-Scenes, TUM RGB-D (timestamp association with a tolerance), world-up from an option, a
// gravity file or the cameras; every bad-input rule, each error naming the file (and line) and the rule;
// and the shared 7-Scenes sample when it is present.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <initializer_list>
#include <numbers>
#include <string>

#include "engine/util/error.h"
#include "host/io/camera_files.h"
#include "host/io/scene_reader.h"
#include "host/io/world_up.h"
#include "tests/support/scene_fixtures.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using host::read_scene;
using host::SceneLayout;
using host::SceneReadOptions;
using test::TempDir;

std::vector<Eigen::Matrix4d> walk(int n, double step = 0.05, double yaw_step = 0.1) {
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < n; ++i)
    poses.push_back(test::level_camera({1.0 + step * i, 2.0, 1.4}, 0.3 + yaw_step * i));
  return poses;
}

// The message of the Error that f throws; a test failure when it throws none.
template <typename F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "threw a non-Error exception: " << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no error was thrown";
  return "";
}

void expect_mentions(const std::string& message, std::initializer_list<std::string> parts) {
  for (const auto& p : parts)
    EXPECT_NE(message.find(p), std::string::npos) << "'" << p << "' not in: " << message;
}

SceneReadOptions identity_world() {
  SceneReadOptions o;
  o.up = Eigen::Vector3d::UnitZ();
  o.floor = host::FloorMode::keep;
  return o;
}

void expect_same_pose(const Eigen::Matrix4d& a, const Eigen::Matrix4d& b, double tol = 1e-7) {
  EXPECT_LT((a - b).cwiseAbs().maxCoeff(), tol) << a << "\nvs\n" << b;
}

// ---------------------------------------------------------------------------------------- ScanNet

TEST(ScanNetReader, PythonExporterNaming) {
  TempDir dir("scannet");
  const auto poses = walk(5);
  test::write_scannet(dir.path(), poses, false);
  EXPECT_EQ(host::detect_layout(dir.str()), SceneLayout::scannet);
  const auto scene = read_scene(dir.str());
  EXPECT_EQ(scene.layout, SceneLayout::scannet);
  ASSERT_EQ(scene.size(), 5u);
  EXPECT_EQ(scene.width, 64);
  EXPECT_EQ(scene.height, 48);
  EXPECT_EQ(scene.depth_width, 64);
  EXPECT_TRUE(scene.warnings.empty());
  EXPECT_EQ(scene.alignment.up_source, host::UpSource::layout);  // ScanNet is z-up: poses kept as written
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(scene.frames[i].id, std::to_string(i));
    expect_same_pose(scene.frames[i].pose, poses[i]);
    EXPECT_NEAR(scene.frames[i].timestamp_s, i / 30.0, 1e-12);
  }
  EXPECT_DOUBLE_EQ(scene.frames[0].K(0, 0), 50);
  EXPECT_DOUBLE_EQ(scene.frames[0].K(1, 2), 23.5);
  const cv::Mat depth = scene.load_depth(2);
  EXPECT_FLOAT_EQ(depth.at<float>(10, 10), 1.5f);
  const cv::Mat rgb = scene.load_color(3);
  EXPECT_EQ(rgb.type(), CV_8UC3);
}

TEST(ScanNetReader, SensReaderNaming) {
  TempDir dir("scannet_sens");
  const auto poses = walk(4);
  test::write_scannet(dir.path(), poses, true);
  EXPECT_EQ(host::detect_layout(dir.str()), SceneLayout::scannet_sens);
  const auto scene = read_scene(dir.str());
  ASSERT_EQ(scene.size(), 4u);
  EXPECT_EQ(scene.frames[1].id, "000001");
  expect_same_pose(scene.frames[3].pose, poses[3]);
  EXPECT_FLOAT_EQ(scene.load_depth(0).at<float>(0, 0), 1.5f);  // 16-bit PGM, millimetres
  // Forcing the other naming finds no frames and says what it looked for.
  SceneReadOptions o;
  o.layout = SceneLayout::scannet;
  expect_mentions(error_of([&] { read_scene(dir.str(), o); }), {"color/0.jpg", "pose/0.txt"});
}

TEST(ScanNetReader, InvalidPosesAreSkippedWithOneCountingWarning) {
  TempDir dir("scannet_inf");
  test::write_scannet(dir.path(), walk(6), false);
  Eigen::Matrix4d bad = Eigen::Matrix4d::Constant(-std::numeric_limits<double>::infinity());
  test::write_text(dir.path() / "pose" / "1.txt", test::matrix_text(bad));
  test::write_text(dir.path() / "pose" / "4.txt",
                   "nan nan nan nan\nnan nan nan nan\nnan nan nan nan\nnan nan nan nan\n");
  const auto scene = read_scene(dir.str());
  ASSERT_EQ(scene.size(), 4u);
  EXPECT_EQ(scene.frames[1].id, "2");
  ASSERT_EQ(scene.skipped.size(), 2u);
  ASSERT_EQ(scene.warnings.size(), 1u);
  expect_mentions(scene.warnings[0], {"skipped 2 of 6", "invalid", "1, 4"});
}

TEST(ScanNetReader, AllPosesInvalidIsNoUsableFrames) {
  TempDir dir("scannet_none");
  test::write_scannet(dir.path(), walk(2), false);
  const std::string inf =
      test::matrix_text(Eigen::Matrix4d::Constant(-std::numeric_limits<double>::infinity()));
  test::write_text(dir.path() / "pose" / "0.txt", inf);
  test::write_text(dir.path() / "pose" / "1.txt", inf);
  expect_mentions(error_of([&] { read_scene(dir.str()); }), {dir.str(), "no usable frames", "2 skipped"});
}

TEST(ScanNetReader, MissingIntrinsicsAndMissingDepth) {
  TempDir dir("scannet_missing");
  test::write_scannet(dir.path(), walk(3), false);
  fs::remove(dir.path() / "depth" / "1.png");
  expect_mentions(error_of([&] { read_scene(dir.str()); }), {"depth/1.png", "depth image is missing"});
  fs::remove(dir.path() / "intrinsic" / "intrinsic_color.txt");
  expect_mentions(error_of([&] { read_scene(dir.str()); }), {"intrinsic_color.txt", "missing"});
}

// ---------------------------------------------------------------------------------------- 7-Scenes

TEST(SevenScenesReader, ReadsFramesIntrinsicsAndDepth) {
  TempDir dir("7scenes");
  const auto poses = walk(4);
  test::write_seven_scenes(dir.path(), poses, {}, 150);
  EXPECT_EQ(host::detect_layout(dir.str()), SceneLayout::seven_scenes);
  const auto scene = read_scene(dir.str(), identity_world());
  ASSERT_EQ(scene.size(), 4u);
  EXPECT_EQ(scene.frames[0].id, "000150");
  EXPECT_NEAR(scene.frames[0].timestamp_s, 5.0, 1e-12);
  EXPECT_EQ(scene.alignment.up_source, host::UpSource::option);
  for (size_t i = 0; i < 4; ++i) expect_same_pose(scene.frames[i].pose, poses[i]);
  EXPECT_DOUBLE_EQ(scene.frames[2].K(0, 2), 31.5);
  EXPECT_FLOAT_EQ(scene.load_depth(1).at<float>(5, 5), 2.0f);
  // 65535 is 7-Scenes' "no depth".
  test::write_depth_image(dir.path() / "frame-000151.depth.png", 64, 48, 65535);
  EXPECT_FLOAT_EQ(scene.load_depth(1).at<float>(5, 5), 0.0f);
}

// A world tilted by 20° about a horizontal axis: the gravity file, or the camera axes, bring z back up.
TEST(SevenScenesReader, GravityFileAndEstimatedUpGiveZUpWorld) {
  const Eigen::Matrix3d tilt =
      Eigen::AngleAxisd(20 * std::numbers::pi / 180, Eigen::Vector3d(1, 1, 0).normalized())
          .toRotationMatrix();
  auto tilted = walk(12, 0.05, 0.35);  // turning through 4 rad, as a hand-held scan does
  for (auto& p : tilted)
    p.topLeftCorner<3, 3>() = tilt * p.topLeftCorner<3, 3>().eval(),
                       p.block<3, 1>(0, 3) = tilt * p.block<3, 1>(0, 3);

  for (bool gravity_file : {true, false}) {
    SCOPED_TRACE(gravity_file ? "gravity file" : "estimated");
    TempDir dir(gravity_file ? "7scenes_gravity" : "7scenes_estimated");
    test::write_seven_scenes(dir.path(), tilted);
    if (gravity_file) {
      const Eigen::Vector3d down = tilt * Eigen::Vector3d(0, 0, -1);
      std::ostringstream g;
      g.precision(12);
      g << down.x() << "\n" << down.y() << "\n" << down.z() << "\n";
      test::write_text(dir.path() / "gravity-direction.txt", g.str());
    }
    SceneReadOptions o;
    o.floor = host::FloorMode::camera_height;
    const auto scene = read_scene(dir.str(), o);
    EXPECT_EQ(scene.alignment.up_source,
              gravity_file ? host::UpSource::gravity_file : host::UpSource::cameras);
    EXPECT_NEAR(scene.alignment.tilt_deg, 20.0, gravity_file ? 1e-6 : 0.5);
    for (const auto& f : scene.frames) {
      EXPECT_NEAR(f.pose(2, 1), -1.0, gravity_file ? 1e-8 : 1e-3);  // camera y (down) is world -z again
      EXPECT_NEAR(f.pose(2, 3), 1.5, 1e-6);  // camera height put at 1.5 m (poses are printed to 9 digits)
    }
  }
}

TEST(SevenScenesReader, UpOptionOverridesGravityFile) {
  TempDir dir("7scenes_up");
  test::write_seven_scenes(dir.path(), walk(3));
  test::write_text(dir.path() / "gravity-direction.txt", "1 0 0\n");
  SceneReadOptions o;
  o.up = Eigen::Vector3d(0, 0, 2);  // need not be unit
  o.floor = host::FloorMode::keep;
  const auto scene = read_scene(dir.str(), o);
  EXPECT_EQ(scene.alignment.up_source, host::UpSource::option);
  EXPECT_NEAR(scene.alignment.tilt_deg, 0, 1e-12);
  o.up = Eigen::Vector3d(0, 0, 0);
  expect_mentions(error_of([&] { read_scene(dir.str(), o); }), {"--up", "non-zero"});
  test::write_text(dir.path() / "gravity-direction.txt", "0 0 -0.5\n");
  expect_mentions(error_of([&] { read_scene(dir.str()); }), {"gravity-direction.txt", "unit vector"});
}

// ---------------------------------------------------------------------------------------- TUM

TEST(TumReader, NearestTimestampAssociationWithTolerance) {
  TempDir dir("tum");
  const std::vector<double> rgb{10.000, 10.033, 10.066, 10.100, 10.133};
  // Poses near the first three rgb frames, none within 0.02 s of 10.100, one 0.017 s after 10.133.
  const std::vector<double> pose_t{9.990, 10.001, 10.040, 10.067, 10.150, 10.300};
  const auto poses = walk(6);
  test::write_tum(dir.path(), rgb, 0.004, pose_t, poses);
  EXPECT_EQ(host::detect_layout(dir.str()), SceneLayout::tum);
  SceneReadOptions o;
  o.intrinsics_file = dir.str("camera.txt");
  o.up = Eigen::Vector3d::UnitZ();
  o.floor = host::FloorMode::keep;
  const auto scene = read_scene(dir.str(), o);
  ASSERT_EQ(scene.size(), 4u);
  EXPECT_EQ(scene.frames[0].id, "10.000000");
  EXPECT_NEAR(scene.frames[3].timestamp_s, 10.133, 1e-9);
  expect_same_pose(scene.frames[0].pose, poses[1], 1e-6);  // 10.001 beats 9.990
  expect_same_pose(scene.frames[1].pose, poses[2], 1e-6);  // 10.040 (7 ms) beats 10.001 (32 ms)
  expect_same_pose(scene.frames[3].pose, poses[4], 1e-6);
  EXPECT_NE(scene.frames[3].pose_source.find("groundtruth.txt:8"), std::string::npos)
      << scene.frames[3].pose_source;
  ASSERT_EQ(scene.skipped.size(), 1u);
  EXPECT_EQ(scene.skipped[0].id, "10.100000");
  ASSERT_EQ(scene.warnings.size(), 1u);
  expect_mentions(scene.warnings[0], {"skipped 1 of 5", "groundtruth pose", "0.02"});
  EXPECT_FLOAT_EQ(scene.load_depth(0).at<float>(1, 1), 1.5f);  // 7500 / 5000 per metre

  // A tighter tolerance loses the 17 ms match as well; a depth offset beyond it loses every frame.
  o.tum_max_time_difference_s = 0.010;
  EXPECT_EQ(read_scene(dir.str(), o).size(), 3u);
  TempDir far("tum_far");
  test::write_tum(far.path(), rgb, 0.05, pose_t, poses);
  o.intrinsics_file = far.str("camera.txt");
  expect_mentions(error_of([&] { read_scene(far.str(), o); }),
                  {far.str(), "no usable frames", "no depth image"});
}

TEST(TumReader, IntrinsicsAndGroundtruthRules) {
  TempDir dir("tum_rules");
  test::write_tum(dir.path(), {1.0, 1.1}, 0.0, {1.0, 1.1}, walk(2));
  expect_mentions(error_of([&] { read_scene(dir.str()); }), {dir.str(), "needs intrinsics"});
  SceneReadOptions o;
  o.intrinsics_file = dir.str("camera.txt");
  test::write_text(dir.path() / "groundtruth.txt",
                   "# t tx ty tz qx qy qz qw\n1.0 0 0 1 0 0 0 1\n1.1 0 0 1 0 0 1\n");
  expect_mentions(error_of([&] { read_scene(dir.str(), o); }),
                  {"groundtruth.txt:3", "8 numbers", "7 fields"});
  test::write_text(dir.path() / "groundtruth.txt", "1.0 0 0 1 0 0 0 1\n1.1 0 inf 1 0 0 0 1\n");
  expect_mentions(error_of([&] { read_scene(dir.str(), o); }), {"groundtruth.txt:2", "not finite"});
  test::write_text(dir.path() / "groundtruth.txt", "1.0 0 0 1 0 0 0 1\n1.1 0 0 1 0 0 0 1.2\n");
  expect_mentions(error_of([&] { read_scene(dir.str(), o); }), {"groundtruth.txt:2", "unit quaternion"});
}

// ---------------------------------------------------------------------------------------- bad input

class BadInput : public ::testing::Test {
 protected:
  void SetUp() override { test::write_seven_scenes(dir.path(), walk(4)); }
  fs::path file(const std::string& name) const { return dir.path() / name; }
  std::string read_error(const SceneReadOptions& o = identity_world()) const {
    return error_of([&] { read_scene(dir.str(), o); });
  }
  TempDir dir{"bad"};
};

TEST_F(BadInput, MissingColourImage) {
  fs::remove(file("frame-000002.color.png"));
  expect_mentions(read_error(), {file("frame-000002.color.png").string(), "colour image is missing"});
}

TEST_F(BadInput, UnreadableImage) {
  test::write_text(file("frame-000000.color.png"), "this is not a PNG file\n");
  expect_mentions(read_error(), {file("frame-000000.color.png").string(), "cannot decode"});
  test::write_color_image(file("frame-000000.color.png"), 64, 48);
  test::write_text(file("frame-000000.depth.png"), "garbage");
  expect_mentions(read_error(), {file("frame-000000.depth.png").string(), "cannot decode"});
}

TEST_F(BadInput, DepthOfTheWrongPixelType) {
  cv::imwrite(file("frame-000000.depth.png").string(), cv::Mat(48, 64, CV_8UC1, cv::Scalar(7)));
  expect_mentions(read_error(), {file("frame-000000.depth.png").string(), "must be 16-bit", "8-bit"});
}

TEST_F(BadInput, ImageOfAnotherSizeThanTheFirst) {
  test::write_color_image(file("frame-000003.color.png"), 80, 48);
  const auto scene = read_scene(dir.str(), identity_world());  // images are decoded on demand...
  expect_mentions(error_of([&] { scene.load_color(3); }),
                  {file("frame-000003.color.png").string(), "80x48", "64x48"});
  SceneReadOptions o = identity_world();
  o.verify_all_images = true;  // ...or all up-front
  expect_mentions(read_error(o), {file("frame-000003.color.png").string(), "80x48"});
}

TEST_F(BadInput, PoseWithout16Numbers) {
  test::write_text(file("frame-000001.pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0\n");
  expect_mentions(read_error(), {file("frame-000001.pose.txt").string(), "16 numbers", "holds 15"});
  test::write_text(file("frame-000001.pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0 1\n1\n");
  expect_mentions(read_error(), {file("frame-000001.pose.txt").string(), "16 numbers", "holds 17"});
  test::write_text(file("frame-000001.pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 one 0\n0 0 0 1\n");
  expect_mentions(read_error(), {file("frame-000001.pose.txt").string() + ":3", "'one' is not a number"});
}

TEST_F(BadInput, NanAndInfInAPose) {
  test::write_text(file("frame-000002.pose.txt"), "1 0 0 0\nnan 1 0 0\n0 0 1 0\n0 0 0 1\n");
  expect_mentions(read_error(),
                  {file("frame-000002.pose.txt").string() + ":2", "inf or nan", "must be finite"});
  test::write_text(file("frame-000002.pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 inf\n0 0 0 1\n");
  expect_mentions(read_error(), {file("frame-000002.pose.txt").string() + ":3", "inf or nan"});
}

TEST_F(BadInput, RotationNotOrthonormal) {
  Eigen::Matrix4d p = walk(1)[0];
  p.topLeftCorner<3, 3>() *= 1.01;  // a scaled pose: max|RᵀR − I| ≈ 0.02
  test::write_text(file("frame-000001.pose.txt"), test::matrix_text(p));
  expect_mentions(read_error(),
                  {file("frame-000001.pose.txt").string(), "not orthonormal", "tolerance 0.001"});
  // Within the tolerance (text files printed with few digits) the rotation is accepted and projected.
  p = walk(1)[0];
  p.topLeftCorner<3, 3>() *= 1 + 2e-4;
  test::write_text(file("frame-000001.pose.txt"), test::matrix_text(p));
  const auto scene = read_scene(dir.str(), identity_world());
  const Eigen::Matrix3d R = scene.frames[1].pose.topLeftCorner<3, 3>();
  EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
  // A reflection and a bad bottom row are refused too.
  p = walk(1)[0];
  p.col(0) *= -1;
  test::write_text(file("frame-000001.pose.txt"), test::matrix_text(p));
  expect_mentions(read_error(), {file("frame-000001.pose.txt").string(), "det", "reflection"});
  p = walk(1)[0];
  p(3, 0) = 0.5;
  test::write_text(file("frame-000001.pose.txt"), test::matrix_text(p));
  expect_mentions(read_error(), {file("frame-000001.pose.txt").string(), "bottom row", "0 0 0 1"});
}

TEST_F(BadInput, ImageSizeDisagreesWithK) {
  test::write_text(file("camera-intrinsics.txt"), "585 0 320\n0 585 240\n0 0 1\n");  // K of 640x480 images
  expect_mentions(read_error(), {file("frame-000000.color.png").string(), "64x48", "camera-intrinsics.txt",
                                 "another image size"});
}

TEST_F(BadInput, BadIntrinsicsFile) {
  test::write_text(file("camera-intrinsics.txt"), "585 0 320\n0 585\n");
  expect_mentions(read_error(), {file("camera-intrinsics.txt").string(), "9 numbers", "holds 5"});
  test::write_text(file("camera-intrinsics.txt"), "-50 0 31.5\n0 50 23.5\n0 0 1\n");
  expect_mentions(read_error(), {file("camera-intrinsics.txt").string(), "fx > 0"});
}

TEST_F(BadInput, MissingPoseFile) {
  fs::remove(file("frame-000003.pose.txt"));
  expect_mentions(read_error(), {file("frame-000003.pose.txt").string(), "pose file is missing"});
}

TEST(NoUsableFrames, EmptyOrMissingFolder) {
  TempDir dir("empty");
  expect_mentions(error_of([&] { read_scene(dir.str()); }), {dir.str(), "no known scene layout"});
  expect_mentions(error_of([&] { read_scene(dir.str("nope")); }), {"nope", "not a folder"});
  SceneReadOptions o;
  o.layout = SceneLayout::seven_scenes;
  expect_mentions(error_of([&] { read_scene(dir.str(), o); }), {dir.str(), "no 7-Scenes frames"});
}

// ---------------------------------------------------------------------------------------- world up

TEST(WorldUp, CameraAxesEstimateRecoversTilt) {
  for (double tilt_deg : {0.0, 7.0, 35.0}) {
    const Eigen::Matrix3d tilt =
        Eigen::AngleAxisd(tilt_deg * std::numbers::pi / 180, Eigen::Vector3d(0.3, 1, 0).normalized())
            .toRotationMatrix();
    std::vector<Eigen::Matrix4d> poses;
    for (const auto& p : walk(30, 0.02, 0.2)) {
      Eigen::Matrix4d q = p;
      // Pitch and roll jitter of a hand-held camera, then the world tilt.
      const double k = double(poses.size());
      q.topLeftCorner<3, 3>() =
          tilt * p.topLeftCorner<3, 3>() *
          Eigen::AngleAxisd(0.15 * std::sin(k), Eigen::Vector3d::UnitX()).toRotationMatrix() *
          Eigen::AngleAxisd(0.03 * std::cos(1.7 * k), Eigen::Vector3d::UnitZ()).toRotationMatrix();
      poses.push_back(q);
    }
    const auto est = host::estimate_up_from_cameras(poses);
    const Eigen::Vector3d truth = tilt * Eigen::Vector3d::UnitZ();
    EXPECT_LT(std::acos(std::min(1.0, est.up.dot(truth))) * 180 / std::numbers::pi, 1.5)
        << "tilt " << tilt_deg;
  }
}

// ---------------------------------------------------------------------------------------- shared sample

TEST(SharedSample, SevenScenesRedkitchen50) {
  const fs::path dir = fs::path(UNIPLANE_SHARED_DATA_DIR) / "7scenes-redkitchen-50";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
  const auto scene = read_scene(dir.string());
  EXPECT_EQ(scene.layout, SceneLayout::seven_scenes);
  ASSERT_EQ(scene.size(), 50u);
  EXPECT_EQ(scene.frames.front().id, "000150");
  EXPECT_EQ(scene.frames.back().id, "000199");
  EXPECT_EQ(scene.width, 640);
  EXPECT_EQ(scene.height, 480);
  EXPECT_TRUE(scene.has_depth());
  EXPECT_DOUBLE_EQ(scene.frames[0].K(0, 0), 585);
  EXPECT_EQ(scene.alignment.up_source, host::UpSource::gravity_file);
  // Gravity-aligned: the hand-held camera's "down" axis points mostly down, and it is held at a height
  // a person holds a camera above the floor that was found.
  double mean_down = 0;
  for (const auto& f : scene.frames) {
    mean_down += f.pose(2, 1) / 50.0;
    EXPECT_GT(f.pose(2, 3), 0.5);
    EXPECT_LT(f.pose(2, 3), 2.5);
  }
  EXPECT_LT(mean_down, -0.8);
  const cv::Mat depth = scene.load_depth(0);
  EXPECT_EQ(depth.cols, 640);
  EXPECT_GT(cv::countNonZero(depth), 640 * 480 / 2);
}

}  // namespace
}  // namespace uniplane
