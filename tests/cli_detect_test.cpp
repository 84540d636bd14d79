// `uniplane detect` through the real executable with random weights of the tiny network: it runs end to
// end on the shared 7-Scenes sample, a `uniplane synth` scene and a TUM-layout folder; every file it
// writes reads back (planes.json, planes.glb with tinygltf, planes_mesh.ply, run.json); the planes are in
// the input's own world frame (run.json's world_from_input takes them into the fragment volumes); bad
// input fails with one clear message and writes nothing.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/export/gltf.h"
#include "host/export/planes_json.h"
#include "host/export/ply_reader.h"
#include "tests/support/run_cli.h"
#include "tests/support/scene_fixtures.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shell_quoted;
using test::TempDir;

// Random weights of the tiny network, validation on.
test::CliResult detect(const std::string& scene, const std::string& out, const std::string& extra = "") {
  return run_cli(UNIPLANE_CLI, "--validation --no-cache detect " + shell_quoted(scene) + " -o " +
                                   shell_quoted(out) + " --config tiny" + extra);
}

using test::read_json;

// Every output reads back, agrees on the plane count, and the planes lie in the input's frame.
void expect_outputs(const std::string& out, const test::CliResult& r) {
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;  // no validation message
  EXPECT_NE(r.output.find("RANDOM weights"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fragment 1/"), std::string::npos) << r.output;  // progress
  for (const char* f : {"planes.json", "planes.glb", "planes_mesh.ply", "run.json"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(out) / f)) << f;
  const host::PlaneSet set = host::read_planes_json(out + "/planes.json");
  const tinygltf::Model glb = host::load_glb(out + "/planes.glb");
  EXPECT_EQ(glb.meshes.size(), set.planes.size());
  const nlohmann::json run = read_json(out + "/run.json");
  EXPECT_EQ(run.at("planes").get<size_t>(), set.planes.size());
  EXPECT_TRUE(run.at("random_weights").get<bool>());
  ASSERT_FALSE(run.at("fragments").empty());
  if (!set.planes.empty()) {
    const host::PlyMesh ply = host::read_ply(out + "/planes_mesh.ply");
    EXPECT_GT(ply.vertices.size(), 0u);
    EXPECT_TRUE(fs::is_regular_file(fs::path(out) / "planes.png"));
  }
  // world_from_input takes every exported vertex into the union of the fragment volumes (aligned frame).
  Eigen::Matrix4d w;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) w(i, j) = run.at("world_from_input").at(i).at(j).get<double>();
  for (const host::Plane& p : set.planes)
    for (const Eigen::Vector3d& v : p.vertices) {
      const Eigen::Vector3d a = (w * v.homogeneous()).head<3>();
      bool inside = false;
      for (const auto& f : run.at("fragments")) {
        const Eigen::Vector3d lo(f.at("volume_origin")[0], f.at("volume_origin")[1],
                                 f.at("volume_origin")[2]);
        const Eigen::Vector3d hi =
            lo + Eigen::Vector3d(f.at("volume_size")[0], f.at("volume_size")[1], f.at("volume_size")[2]);
        inside = inside || ((a.array() >= lo.array() - 0.1).all() && (a.array() <= hi.array() + 0.1).all());
      }
      ASSERT_TRUE(inside) << "plane " << p.id << " vertex " << v.transpose() << " (aligned " << a.transpose()
                          << ") is in no fragment volume";
    }
}

TEST(CliDetect, SharedSevenScenesSample) {
  const std::string scene = UNIPLANE_SHARED_DATA_DIR "/7scenes-redkitchen-50";
  if (!fs::is_directory(scene)) GTEST_SKIP() << scene << " is absent";
  TempDir dir("cli-detect-7scenes");
  const std::string out = dir / "out";
  const auto r = detect(scene, out);
  expect_outputs(out, r);
  // Its world is not z-up (a 115° tilt): the alignment is not the identity.
  const nlohmann::json run = read_json(out + "/run.json");
  EXPECT_GT(std::abs(run.at("world_from_input")[2][2].get<double>() - 1.0), 0.1);
}

TEST(CliDetect, SynthScene) {
  TempDir dir("cli-detect-synth");
  const auto s = run_cli(UNIPLANE_CLI, "--no-cache synth --out " + shell_quoted(dir.str()) +
                                           " --scenes 1 --seed 11 --frames 90 --width 64 --height 48 "
                                           "--samples 1 --no-shadows --no-photos");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const std::string out = dir / "out";
  expect_outputs(out, detect(dir / "synth_s11_000", out, " --max-fragments 1"));
}

TEST(CliDetect, TumLayoutFolder) {
  TempDir dir("cli-detect-tum");
  std::vector<double> times;
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 4; ++i) {  // 0.15 m steps: every frame is a keyframe
    times.push_back(1.0 + 0.1 * i);
    poses.push_back(test::level_camera(Eigen::Vector3d(0.15 * i, 0, 1.4), 0.3 * i));
  }
  test::write_tum(dir.path() / "scene", times, 0.005, times, poses);
  const std::string out = dir / "out";
  expect_outputs(out, detect(dir / "scene", out, " --intrinsics " + shell_quoted(dir / "scene/camera.txt")));
}

TEST(CliDetect, BadInputFailsCleanlyAndWritesNothing) {
  TempDir dir("cli-detect-bad");
  const std::string out = dir / "out";
  const auto missing = detect(dir / "nosuch", out);
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find(dir / "nosuch"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(out));

  // Weights that are not a safetensors file.
  test::write_text(dir.path() / "bad.safetensors", "not a checkpoint");
  std::vector<Eigen::Matrix4d> poses;
  for (int i = 0; i < 3; ++i) poses.push_back(test::level_camera(Eigen::Vector3d(0.2 * i, 0, 1.4), 0.0));
  test::write_seven_scenes(dir.path() / "scene", poses);
  const auto bad = detect(dir / "scene", out, " --weights " + shell_quoted(dir / "bad.safetensors"));
  EXPECT_NE(bad.exit_code, 0);
  EXPECT_NE(bad.output.find("bad.safetensors"), std::string::npos) << bad.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace uniplane
