// `uniplane reconstruct` through the real executable on a tiny `uniplane synth` room with the tiny
// network: a folder gets every file, the previews (plan view and three keyframe overlays) and, with
// --online, the plane set after each fragment; a .glb / .ply / .json OUT gets just that file; --weights
// loads a checkpoint (its config from the metadata); --refine refines the planes against the frames (in
// the input's world frame, textured glb, PSNR in run.json); without weights and without a bundled model it
// warns loudly; a missing scene fails with its name and writes nothing.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "host/export/gltf.h"
#include "host/export/planes_json.h"
#include "host/export/ply_reader.h"
#include "host/pipeline/default_weights.h"
#include "host/pipeline/pipeline_model.h"
#include "tests/support/run_cli.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shell_quoted;

using test::read_json;

size_t files_in(const std::string& dir) {
  size_t n = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir)) n += e.is_regular_file();
  return n;
}

class CliReconstruct : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("cli-reconstruct");
    const auto s = run_cli(UNIPLANE_CLI, "--no-cache synth --out " + shell_quoted(dir_->str()) +
                                             " --scenes 1 --seed 11 --frames 150 --width 64 --height 48 "
                                             "--samples 1 --no-shadows --no-photos");
    ASSERT_EQ(s.exit_code, 0) << s.output;
    scene_ = *dir_ / "synth_s11_000";
  }
  static void TearDownTestSuite() { dir_.reset(); }

  // Random weights of the tiny network, validation on.
  static test::CliResult reconstruct(const std::string& out, const std::string& extra) {
    return run_cli(UNIPLANE_CLI, "--validation --no-cache reconstruct " + shell_quoted(scene_) + " -o " +
                                     shell_quoted(out) + " --config tiny" + extra);
  }

  static std::unique_ptr<test::TempDir> dir_;
  static std::string scene_;
};
std::unique_ptr<test::TempDir> CliReconstruct::dir_;
std::string CliReconstruct::scene_;

TEST_F(CliReconstruct, FolderWithPreviewsAndOnlineUpdates) {
  const std::string out = *dir_ / "out", online = *dir_ / "online";
  const auto r = reconstruct(out, " --random-weights --max-fragments 2 --online " + shell_quoted(online));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;
  EXPECT_NE(r.output.find("RANDOM weights"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fragment 1/2 [##########..........]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fragment 2/2 [####################]"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ETA"), std::string::npos) << r.output;

  for (const char* f : {"planes.json", "planes.glb", "planes_mesh.ply", "run.json", "planes.png", "plan.png"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(out) / f)) << f;
  const host::PlaneSet set = host::read_planes_json(out + "/planes.json");
  ASSERT_FALSE(set.planes.empty()) << r.output;
  EXPECT_EQ(host::load_glb(out + "/planes.glb").meshes.size(), set.planes.size());
  const nlohmann::json run = read_json(out + "/run.json");
  EXPECT_EQ(run.at("command"), "reconstruct");
  EXPECT_TRUE(run.at("random_weights").get<bool>());
  EXPECT_EQ(run.at("fragments").size(), 2u);
  EXPECT_EQ(run.at("planes").get<size_t>(), set.planes.size());

  // Three keyframe overlays, each the photo's size, some pixels changed by the planes.
  size_t overlays = 0;
  for (const auto& e : fs::directory_iterator(out)) {
    if (e.path().filename().string().rfind("keyframe_", 0) != 0) continue;
    ++overlays;
    const cv::Mat img = cv::imread(e.path().string(), cv::IMREAD_COLOR);
    ASSERT_FALSE(img.empty()) << e.path();
    EXPECT_EQ(img.cols, 64);
    EXPECT_EQ(img.rows, 48);
  }
  EXPECT_EQ(overlays, 3u);
  const cv::Mat plan = cv::imread(out + "/plan.png", cv::IMREAD_COLOR);
  EXPECT_EQ(plan.cols, 960);

  // The online folder holds the state after the last fragment: the final plane set.
  const nlohmann::json progress = read_json(online + "/online.json");
  EXPECT_EQ(progress.at("fragments_done").get<int>(), 2);
  const host::PlaneSet last = host::read_planes_json(online + "/planes.json");
  ASSERT_EQ(last.planes.size(), set.planes.size());
  for (size_t i = 0; i < set.planes.size(); ++i) EXPECT_EQ(last.planes[i].id, set.planes[i].id);
  EXPECT_TRUE(fs::is_regular_file(online + "/planes_mesh.ply"));
}

// The refined planes stay near the unrefined ones, plane by plane (so both are in the same, input world
// frame), the glb carries their textures and run.json the held-out PSNR before and after; with
// --refine-align-iterations run.json reports the multi-view alignment too.
TEST_F(CliReconstruct, RefineStageWritesRefinedTexturedPlanes) {
  const std::string plain = *dir_ / "unrefined", refined = *dir_ / "refined";
  const auto a = reconstruct(plain, " --random-weights --max-fragments 2 --no-previews");
  ASSERT_EQ(a.exit_code, 0) << a.output;
  const auto b = reconstruct(refined,
                             " --random-weights --max-fragments 2 --no-previews --refine "
                             "--refine-steps 10 --refine-frames 8 --refine-width 48");
  ASSERT_EQ(b.exit_code, 0) << b.output;
  EXPECT_FALSE(test::has_validation_message(b.output)) << b.output;
  EXPECT_NE(b.output.find("refine: held-out PSNR"), std::string::npos) << b.output;
  const host::PlaneSet before = host::read_planes_json(plain + "/planes.json");
  const host::PlaneSet after = host::read_planes_json(refined + "/planes.json");
  ASSERT_FALSE(before.planes.empty());
  ASSERT_EQ(after.planes.size(), before.planes.size());
  for (const host::Plane& q : after.planes) {
    const auto it = std::find_if(before.planes.begin(), before.planes.end(),
                                 [&](const host::Plane& p) { return p.id == q.id; });
    ASSERT_NE(it, before.planes.end()) << "plane " << q.id;
    EXPECT_GT(q.normal.normalized().dot(it->normal.normalized()), std::cos(5.0 * M_PI / 180.0)) << q.id;
    EXPECT_NEAR(q.offset, it->offset, 0.1) << q.id;
  }
  const auto glb = host::load_glb(refined + "/planes.glb");
  EXPECT_EQ(glb.meshes.size(), after.planes.size());
  EXPECT_GE(glb.images.size(), 1u);
  for (const char* f : {"planes_mesh.ply", "planes.png"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(refined) / f));
  const nlohmann::json run = read_json(refined + "/run.json");
  const nlohmann::json& r = run.at("refine");
  EXPECT_EQ(r.at("planes_refined").get<size_t>(), after.planes.size());
  EXPECT_EQ(r.at("steps").get<int>(), 10);
  EXPECT_GT(r.at("psnr_heldout_before").get<double>(), 5.0);
  EXPECT_GE(r.at("psnr_heldout_after").get<double>(), r.at("psnr_heldout_before").get<double>());
  EXPECT_FALSE(r.contains("multiview_alignment"));
  EXPECT_FALSE(read_json(plain + "/run.json").contains("refine"));

  const std::string aligned = *dir_ / "aligned";
  const auto c = reconstruct(aligned,
                             " --random-weights --max-fragments 2 --no-previews --refine --refine-steps 2 "
                             "--refine-frames 8 --refine-width 48 --refine-align-iterations 2");
  ASSERT_EQ(c.exit_code, 0) << c.output;
  EXPECT_NE(c.output.find("refine: multi-view alignment 2/2"), std::string::npos) << c.output;
  const nlohmann::json ra = read_json(aligned + "/run.json").at("refine");
  EXPECT_EQ(ra.at("multiview_alignment").at("iterations").get<int>(), 2) << ra.dump(1);
  EXPECT_EQ(ra.at("multiview_alignment").at("robust_loss").size(), 2u) << ra.dump(1);
}

TEST_F(CliReconstruct, BadRefineOptionsAreRefusedBeforeTheReconstruction) {
  const std::string out = *dir_ / "bad-refine";
  const auto r = reconstruct(out, " --random-weights --max-fragments 2 --refine --refine-width 0");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("reconstruct --refine: refine options: width >= 1"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("fragment"), std::string::npos) << r.output;  // nothing was reconstructed
  EXPECT_FALSE(fs::exists(out + "/planes.json"));
}

TEST_F(CliReconstruct, OneFileOfTheAskedFormat) {
  // The .ply (the mesh eval reads); .glb and .json go through the same writer (reconstruction_outputs_test).
  const std::string folder = *dir_ / "single", out = folder + "/planes.ply";
  const auto r = reconstruct(out, " --random-weights --max-fragments 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(files_in(folder), 1u);  // just that file: no run.json, no previews
  const host::PlyMesh ply = host::read_ply(out);
  const std::vector<int> ids = host::vertex_plane_ids(ply, out);
  const std::set<int> planes(ids.begin(), ids.end());
  std::string summary = "\n";  // the last line: "N planes (M too small to export); wrote ..."
  summary += std::to_string(planes.size()) + " planes (";
  EXPECT_NE(r.output.find(summary), std::string::npos) << r.output;
}

TEST_F(CliReconstruct, WeightsFromACheckpoint) {
  const std::string weights = *dir_ / "tiny.safetensors";
  {
    pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
    model.materialize(test::TestDevice::get().ctx(), 9);
    model.save(weights, 7);
  }
  const std::string out = *dir_ / "weighted";
  const auto r = reconstruct(out, " --weights " + shell_quoted(weights) + " --max-fragments 1 --no-previews");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("weights: " + weights + " (step 7)"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("RANDOM"), std::string::npos) << r.output;
  EXPECT_FALSE(read_json(out + "/run.json").at("random_weights").get<bool>());
  EXPECT_FALSE(fs::exists(out + "/plan.png"));
}

// The RGB-only peer through the executable: every file, the cloud in voxels.ply (input frame, plane ids as
// labels) as large as run.json says.
TEST_F(CliReconstruct, NeuralReconRansacBaseline) {
  const std::string out = *dir_ / "neuralrecon";
  const auto r =
      run_cli(UNIPLANE_CLI, "--validation --no-cache baseline neuralrecon-ransac " + shell_quoted(scene_) +
                                " -o " + shell_quoted(out) +
                                " --config tiny --max-fragments 2 --occupancy 0.2 --min-proposal 20");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;
  EXPECT_NE(r.output.find("RANDOM weights"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("fragment 2/2: "), std::string::npos) << r.output;
  for (const char* f : {"planes.json", "planes.glb", "planes_mesh.ply", "voxels.ply", "run.json"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(out) / f)) << f;
  const nlohmann::json run = read_json(out + "/run.json");
  EXPECT_EQ(run.at("command"), "baseline neuralrecon-ransac");
  EXPECT_EQ(run.at("frame"), "input world (the pose files' frame)");
  EXPECT_EQ(run.at("fragments_run").get<int>(), 2);
  const host::PlyMesh voxels = host::read_ply(out + "/voxels.ply");
  EXPECT_EQ(voxels.vertices.size(), run.at("voxels").get<size_t>());
  EXPECT_GT(voxels.vertices.size(), 100u);
  EXPECT_EQ(voxels.labels.size(), voxels.vertices.size());
  EXPECT_EQ(host::read_planes_json(out + "/planes.json").planes.size(), run.at("planes").get<size_t>());
}

// No scene to render: the checks run before any Vulkan work.
TEST(CliReconstructInput, MissingSceneFailsAndWritesNothing) {
  test::TempDir dir("cli-reconstruct-bad");
  const std::string out = dir / "bad", missing = dir / "nosuch";
  const auto r =
      run_cli(UNIPLANE_CLI, "--no-cache reconstruct " + shell_quoted(missing) + " -o " + shell_quoted(out));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find(missing), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // Without --weights and without a bundled model, the warning names where the model was looked for.
  if (pipeline::default_weights_path().empty()) {
    EXPECT_NE(r.output.find("no bundled model"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(pipeline::kBundledModelName), std::string::npos) << r.output;
  }
  const auto both =
      run_cli(UNIPLANE_CLI, "--no-cache reconstruct " + shell_quoted(missing) + " -o " + shell_quoted(out) +
                                " --random-weights --weights x.safetensors");
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.output.find("--random-weights"), std::string::npos) << both.output;
}

}  // namespace
}  // namespace uniplane
