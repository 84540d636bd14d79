// `uniplane refine` through the executable on the box room scan (tests/support/room_scan.h: painted
// faces, a 7-Scenes folder whose world is not z-up, so the reader aligns it): planes.json written from
// the room's true faces comes back in the input's own frame (unperturbed planes stay where they are), a
// perturbed start gains held-out PSNR and comes closer to the truth in boundary IoU, F-score and VOI
// against the true plane mesh are reported, every output file is written, --mlp refines through the
// boundary and colour MLPs (fitted to the start, reported in refine.json), and bad input fails with a
// message naming the file.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "host/export/gltf.h"
#include "host/export/planes_json.h"
#include "host/export/ply_writer.h"
#include "host/planes/polygon_triangulation.h"
#include "tests/support/room_scan.h"
#include "tests/support/run_cli.h"

namespace uniplane {
namespace {

using test::run_cli;
using test::shell_quoted;

class CliRefine : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("cli-refine");
    const test::BoxRoom room = test::small_box_room();
    test::write_seven_scenes_scan(*dir_ / "scan", room, test::box_room_views(room));
    // The room's faces as planes.json (each rect's four corners).
    host::PlaneSet set;
    int id = 0;
    for (const auto& r : test::scene_rects(room)) {
      host::Plane p;
      p.id = id++;
      p.normal = r.normal;
      p.offset = r.offset;
      int flat = 0;
      for (int k = 1; k < 3; ++k)
        if (std::abs(r.normal[k]) > std::abs(r.normal[flat])) flat = k;
      const int a = (flat + 1) % 3, b = (flat + 2) % 3;
      std::vector<Eigen::Vector3d> loop(4, r.lo);
      loop[1][a] = r.hi[a];
      loop[2][a] = r.hi[a], loop[2][b] = r.hi[b];
      loop[3][b] = r.hi[b];
      p.polygons = {loop};
      host::mesh_from_polygons(p);
      set.planes.push_back(p);
    }
    planes_ = set;
    host::write_ply(*dir_ / "room_planes.ply", test::box_room_plane_mesh(room));
    host::write_planes_json(*dir_ / "planes.json", set);
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string refine(const std::string& out, const std::string& extra) {
    return "--no-cache refine " + shell_quoted(*dir_ / "scan") + " --planes " +
           shell_quoted(*dir_ / "planes.json") + " -o " + shell_quoted(*dir_ / out) +
           " --width 96 --frames 12 --holdout-every 3 " + extra;
  }
  static std::unique_ptr<test::TempDir> dir_;
  static host::PlaneSet planes_;
};
std::unique_ptr<test::TempDir> CliRefine::dir_;
host::PlaneSet CliRefine::planes_;

TEST_F(CliRefine, KeepsTheInputFrameAndImprovesAPerturbedStart) {
  // Unperturbed, a few steps: the planes come back where they were, in the input's frame.
  auto r = run_cli(UNIPLANE_CLI, refine("same", "--steps 4 --eval-every 2 --eval-gt " +
                                                    shell_quoted(*dir_ / "room_planes.ply")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("refine: step 2/4"), std::string::npos) << r.output;  // progress
  const host::PlaneSet same = host::read_planes_json(*dir_ / "same/planes.json");
  ASSERT_EQ(same.planes.size(), planes_.planes.size());
  for (size_t i = 0; i < same.planes.size(); ++i) {
    EXPECT_GT(same.planes[i].normal.dot(planes_.planes[i].normal), std::cos(1.0 * M_PI / 180)) << i;
    EXPECT_NEAR(same.planes[i].offset, planes_.planes[i].offset, 0.02) << i;
  }
  for (const char* f :
       {"same/planes.json", "same/planes.glb", "same/compare.png", "same/novel_view.png", "same/refine.json"})
    EXPECT_TRUE(std::filesystem::exists(*dir_ / f)) << f;
  {  // the paper's metrics against the room's true plane mesh: the true faces score high before and after
    std::ifstream in(*dir_ / "same/refine.json");
    const nlohmann::json j = nlohmann::json::parse(in);
    EXPECT_GT(j["eval_before"]["fscore"].get<double>(), 0.8) << j.dump(1);
    EXPECT_GT(j["eval_after"]["fscore"].get<double>(), 0.8) << j.dump(1);
    EXPECT_GE(j["eval_after"]["voi"].get<double>(), 0.0) << j.dump(1);
  }
  const tinygltf::Model glb = host::load_glb(*dir_ / "same/planes.glb");
  EXPECT_EQ(glb.textures.size(), planes_.planes.size());  // one baked texture per plane

  // Perturbed (5°, 5 cm, boundaries shrunk 20%): held-out PSNR and boundary IoU improve.
  r = run_cli(UNIPLANE_CLI, refine("perturbed", "--perturb --steps 60 --eval-every 20"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(*dir_ / "perturbed/refine.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_GT(j["psnr_heldout_after"].get<double>(), j["psnr_heldout_before"].get<double>() + 1.0) << j.dump(1);
  EXPECT_GT(j["errors_after"]["boundary_iou_area_weighted"].get<double>(),
            j["errors_before"]["boundary_iou_area_weighted"].get<double>())
      << j.dump(1);
}

// The multi-view alignment before the photometric fit: reported per iteration, its robust loss falls,
// the geometry it leaves is closer to the truth, and the photometric fit then keeps it.
TEST_F(CliRefine, MultiViewAlignmentMovesThePlanesTowardTheTruth) {
  const auto r =
      run_cli(UNIPLANE_CLI, refine("aligned", "--perturb --steps 20 --eval-every 10 --align-iterations 4"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("refine: multi-view alignment 4/4"), std::string::npos) << r.output;
  std::ifstream in(*dir_ / "aligned/refine.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["photometric_geometry"], false);
  const nlohmann::json& a = j["multiview_alignment"];
  EXPECT_EQ(a["iterations"], 4) << j.dump(1);
  const auto loss = a["robust_loss"].get<std::vector<double>>();
  ASSERT_EQ(loss.size(), 4u);
  EXPECT_LT(loss.back(), loss.front()) << j.dump(1);
  EXPECT_TRUE(a["psnr_heldout_aligned"].is_number());
  const double before = j["errors_before"]["normal_deg_area_weighted"].get<double>();
  EXPECT_NEAR(before, 5.0, 1e-3);
  EXPECT_LT(j["errors_after"]["normal_deg_area_weighted"].get<double>(), before - 0.5) << j.dump(1);
  EXPECT_LT(j["errors_after"]["offset_m_area_weighted"].get<double>(),
            j["errors_before"]["offset_m_area_weighted"].get<double>() - 0.005)
      << j.dump(1);
}

// Through the MLP fields: fitted closely to the perturbed start, then the held-out PSNR rises.
TEST_F(CliRefine, RefinesThroughTheMlps) {
  const auto r =
      run_cli(UNIPLANE_CLI, refine("mlp", "--perturb --mlp --mlp-fit-steps 100 --steps 40 --eval-every 20"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;
  EXPECT_NE(r.output.find("refine: MLPs fitted"), std::string::npos) << r.output;
  std::ifstream in(*dir_ / "mlp/refine.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  EXPECT_EQ(j["model"], "mlp");
  EXPECT_LT(j["mlp_fit"]["radius_rms_m"].get<double>(), 0.03) << j.dump(1);
  EXPECT_LT(j["mlp_fit"]["colour_rms"].get<double>(), 0.05) << j.dump(1);
  EXPECT_GT(j["psnr_heldout_after"].get<double>(), j["psnr_heldout_before"].get<double>() + 1.0) << j.dump(1);
  const host::PlaneSet set = host::read_planes_json(*dir_ / "mlp/planes.json");
  EXPECT_EQ(set.planes.size(), planes_.planes.size());
  EXPECT_EQ(host::load_glb(*dir_ / "mlp/planes.glb").textures.size(), planes_.planes.size());
}

TEST_F(CliRefine, BadInputFails) {
  auto r =
      run_cli(UNIPLANE_CLI, "--no-cache refine " + shell_quoted(*dir_ / "scan") + " --planes " +
                                shell_quoted(*dir_ / "missing.json") + " -o " + shell_quoted(*dir_ / "bad"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("missing.json"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "bad/planes.json"));
  r = run_cli(UNIPLANE_CLI, refine("bad", "--tau 0"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("tau > 0"), std::string::npos) << r.output;
  r = run_cli(UNIPLANE_CLI, refine("bad", "--align-iterations 2 --multiview-robust-scale 0"));
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("robust scale > 0"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "bad/planes.json"));
}

}  // namespace
}  // namespace uniplane
