// `uniplane info` and `uniplane synth` through the real executable: info on the shared 7-Scenes sample
// prints its 50 frames and the up vector; every bad-input fixture exits non-zero with one line that names
// the file and the rule; a tiny synth scene is read back by info; synth into an existing scene without
// --overwrite fails and leaves the scene as it was.
#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
#include <string>
#include <vector>

#include "tests/support/run_cli.h"
#include "tests/support/scene_fixtures.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::TempDir;

std::string quoted(const std::string& path) {
  return "'" + path + "'";
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  size_t start = 0;
  while (start < text.size()) {
    const size_t end = text.find('\n', start);
    lines.push_back(text.substr(start, end == std::string::npos ? std::string::npos : end - start));
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return lines;
}

void expect_mentions(const std::string& text, std::initializer_list<std::string> parts) {
  for (const auto& p : parts) EXPECT_NE(text.find(p), std::string::npos) << "'" << p << "' not in: " << text;
}

// A failed `uniplane info`: a non-zero exit and exactly one line, the error, naming `parts`.
void expect_one_line_failure(const test::CliResult& r, std::initializer_list<std::string> parts) {
  EXPECT_NE(r.exit_code, 0) << r.output;
  const auto lines = lines_of(r.output);
  ASSERT_EQ(lines.size(), 1u) << r.output;
  EXPECT_EQ(lines[0].rfind("uniplane: error: ", 0), 0u) << lines[0];
  expect_mentions(lines[0], parts);
}

std::vector<Eigen::Matrix4d> walk(int n) {
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < n; ++i) poses.push_back(test::level_camera({1.0 + 0.05 * i, 2.0, 1.4}, 0.3 + 0.1 * i));
  return poses;
}

TEST(CliInfo, SharedSevenScenesSample) {
  const fs::path dir = fs::path(UNIPLANE_SHARED_DATA_DIR) / "7scenes-redkitchen-50";
  if (!fs::is_directory(dir)) GTEST_SKIP() << dir << " is absent";
  const auto r = run_cli(UNIPLANE_CLI, "info " + quoted(dir.string()));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_mentions(r.output, {"layout:     7scenes", "frames:     50 ", "ids 000150 .. 000199", "fx 585.00",
                             "keyframes:", "fragments:"});
  // The up vector, and that it came from the sample's gravity file.
  const auto lines = lines_of(r.output);
  bool up_found = false;
  for (const auto& l : lines)
    if (l.rfind("up:", 0) == 0) {
      up_found = true;
      expect_mentions(l, {"(0.0089, -0.9044, -0.4265)", "gravity-direction.txt"});
    }
  EXPECT_TRUE(up_found) << r.output;
}

class CliInfoBadInput : public ::testing::Test {
 protected:
  void SetUp() override { test::write_seven_scenes(dir.path(), walk(4)); }
  std::string file(const std::string& name) const { return (dir.path() / name).string(); }
  test::CliResult info(const std::string& extra = "") const {
    return run_cli(UNIPLANE_CLI, "info " + quoted(dir.str()) + " --up 0,0,1 --floor keep" + extra);
  }
  TempDir dir{"cli-info-bad"};
};

TEST_F(CliInfoBadInput, TheGoodFixtureIsRead) {
  const auto r = info();
  ASSERT_EQ(r.exit_code, 0) << r.output;
  expect_mentions(r.output, {"frames:     4 ", "up:         (0.0000, 0.0000, 1.0000)"});
}

TEST_F(CliInfoBadInput, MissingColourImage) {
  fs::remove(file("frame-000002.color.png"));
  expect_one_line_failure(info(), {file("frame-000002.color.png"), "colour image is missing"});
}

TEST_F(CliInfoBadInput, UndecodableImage) {
  test::write_text(file("frame-000000.color.png"), "this is not a PNG file\n");
  expect_one_line_failure(info(), {file("frame-000000.color.png"), "cannot decode"});
}

TEST_F(CliInfoBadInput, ImageOfAnotherSizeWithVerify) {
  test::write_color_image(file("frame-000003.color.png"), 80, 48);
  expect_one_line_failure(info(" --verify"), {file("frame-000003.color.png"), "80x48", "64x48"});
}

TEST_F(CliInfoBadInput, PoseWithout16Numbers) {
  test::write_text(file("frame-000001.pose.txt"), "1 0 0 0\n0 1 0 0\n0 0 1 0\n0 0 0\n");
  expect_one_line_failure(info(), {file("frame-000001.pose.txt"), "16 numbers", "holds 15"});
}

TEST_F(CliInfoBadInput, NanInAPose) {
  test::write_text(file("frame-000002.pose.txt"), "1 0 0 0\nnan 1 0 0\n0 0 1 0\n0 0 0 1\n");
  expect_one_line_failure(info(), {file("frame-000002.pose.txt") + ":2", "must be finite"});
}

TEST_F(CliInfoBadInput, RotationNotOrthonormal) {
  Eigen::Matrix4d p = walk(1)[0];
  p.topLeftCorner<3, 3>() *= 1.01;
  test::write_text(file("frame-000001.pose.txt"), test::matrix_text(p));
  expect_one_line_failure(info(), {file("frame-000001.pose.txt"), "not orthonormal"});
}

TEST_F(CliInfoBadInput, ImageSizeDisagreesWithK) {
  test::write_text(file("camera-intrinsics.txt"), "585 0 320\n0 585 240\n0 0 1\n");
  expect_one_line_failure(info(),
                          {file("frame-000000.color.png"), "camera-intrinsics.txt", "another image size"});
}

TEST_F(CliInfoBadInput, BadIntrinsicsFile) {
  test::write_text(file("camera-intrinsics.txt"), "585 0 320\n0 585\n");
  expect_one_line_failure(info(), {file("camera-intrinsics.txt"), "9 numbers"});
}

TEST_F(CliInfoBadInput, MissingPoseFile) {
  fs::remove(file("frame-000003.pose.txt"));
  expect_one_line_failure(info(), {file("frame-000003.pose.txt"), "pose file is missing"});
}

TEST(CliInfo, EmptyAndMissingFolders) {
  TempDir dir("cli-info-empty");
  expect_one_line_failure(run_cli(UNIPLANE_CLI, "info " + quoted(dir.str())),
                          {dir.str(), "no known scene layout"});
  expect_one_line_failure(run_cli(UNIPLANE_CLI, "info " + quoted(dir / "nope")),
                          {dir / "nope", "not a folder"});
}

TEST(CliInfo, BadOptionValues) {
  TempDir dir("cli-info-options");
  test::write_seven_scenes(dir.path(), walk(3));
  expect_one_line_failure(run_cli(UNIPLANE_CLI, "info " + quoted(dir.str()) + " --up 0,zero,1"),
                          {"--up", "'zero' is not a number"});
  expect_one_line_failure(run_cli(UNIPLANE_CLI, "info " + quoted(dir.str()) + " --layout nosuch"),
                          {"--layout nosuch", "unknown"});
}

// ---------------------------------------------------------------------------------------- synth

constexpr const char* kTinySynth =
    " --scenes 1 --seed 7 --frames 3 --width 40 --height 30 --samples 1 "
    "--no-shadows --no-photos";

TEST(CliSynth, TinySceneIsReadByInfo) {
  TempDir dir("cli-synth");
  const auto r =
      run_cli(UNIPLANE_CLI, "--validation --no-cache synth --out " + quoted(dir.str()) + kTinySynth);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;  // no validation message
  const std::string scene = dir / "synth_s7_000";
  for (const char* f : {"planes.json", "planes_mesh.ply", "intrinsic/intrinsic_color.txt", "color/2.jpg",
                        "depth/2.png", "pose/2.txt", "plane_id/2.png"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(scene) / f)) << f;
  const auto info = run_cli(UNIPLANE_CLI, "info " + quoted(scene));
  ASSERT_EQ(info.exit_code, 0) << info.output;
  expect_mentions(info.output, {"layout:     scannet", "frames:     3 (0 skipped)", "colour 40x30",
                                "depth 40x30", "up:         (0.0000, 0.0000, 1.0000)"});
}

TEST(CliSynth, ExistingSceneNeedsOverwrite) {
  TempDir dir("cli-synth-exists");
  const std::string args = "--no-cache synth --out " + quoted(dir.str()) + kTinySynth;
  ASSERT_EQ(run_cli(UNIPLANE_CLI, args).exit_code, 0);
  const fs::path pose = dir.path() / "synth_s7_000/pose/0.txt";
  const auto written = fs::last_write_time(pose);
  const auto again = run_cli(UNIPLANE_CLI, args);
  EXPECT_NE(again.exit_code, 0) << again.output;
  expect_mentions(again.output, {(dir / "synth_s7_000") + ": already exists", "--overwrite"});
  EXPECT_EQ(fs::last_write_time(pose), written);  // untouched
  const auto overwritten = run_cli(UNIPLANE_CLI, args + " --overwrite");
  ASSERT_EQ(overwritten.exit_code, 0) << overwritten.output;
  EXPECT_TRUE(fs::is_regular_file(pose));
}

}  // namespace
}  // namespace uniplane
