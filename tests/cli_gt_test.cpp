// `uniplane gt` and `uniplane baseline ransac` through the executable, on a box room scanned in the test
// (ray-cast depth and painted faces written as a 7-Scenes folder): the GT planes recover the room's planar
// faces (F >= 0.95 against the room's own plane mesh, every face matched by a plane, its colour the
// face's paint, a texture per plane in planes.glb), files are written atomically, the
// baseline's output is scored by `uniplane eval`, and bad input fails cleanly.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>

#include "host/eval/geometry_metrics.h"
#include "host/eval/scene_eval.h"
#include "host/export/gltf.h"
#include "host/export/planes_json.h"
#include "host/export/ply_reader.h"
#include "host/export/ply_writer.h"
#include "tests/support/room_scan.h"
#include "tests/support/run_cli.h"

namespace uniplane {
namespace {

using test::run_cli;

class CliGt : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("cli-gt");
    room_ = test::small_box_room();
    test::write_seven_scenes_scan(*dir_ / "scan", room_, test::box_room_views(room_));
    host::write_ply(*dir_ / "room_planes.ply", test::box_room_plane_mesh(room_));
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::unique_ptr<test::TempDir> dir_;
  static test::BoxRoom room_;
};
std::unique_ptr<test::TempDir> CliGt::dir_;
test::BoxRoom CliGt::room_;

TEST_F(CliGt, RecoversTheRoomsPlanes) {
  const auto r = run_cli(UNIPLANE_CLI, "--no-cache gt '" + (*dir_ / "scan") + "' --keep-world --out '" +
                                           (*dir_ / "gt") + "' --render '" + (*dir_ / "gt.png") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("TSDF fusion: "), std::string::npos) << r.output;  // progress
  for (const char* f :
       {"gt/planes.json", "gt/planes.glb", "gt/planes_mesh.ply", "gt/tsdf_mesh.ply", "gt/run.json", "gt.png"})
    EXPECT_TRUE(std::filesystem::exists(*dir_ / f)) << f;

  // Every planar face of the room is found: a plane with its normal within 3° and offset within 1.5 cm.
  const host::PlaneSet set = host::read_planes_json(*dir_ / "gt/planes.json");
  const auto rects = test::scene_rects(room_);
  // Its colour is the face's paint (the median over the plane's vertices, so the rim near a
  // differently painted neighbour does not move it).
  int worst_color = 0;
  for (size_t i = 0; i < rects.size(); ++i) {
    bool found = false;
    for (const auto& p : set.planes) {
      if (!(p.normal.dot(rects[i].normal) > std::cos(3 * M_PI / 180) &&
            std::abs(p.offset - rects[i].offset) < 0.015))
        continue;
      found = true;
      const auto want = test::box_room_face_color(int(i));
      for (int c = 0; c < 3; ++c)
        worst_color = std::max(worst_color, std::abs(int(p.color[c]) - int(want[c])));
    }
    EXPECT_TRUE(found) << "rect " << i << " normal " << rects[i].normal.transpose() << " offset "
                       << rects[i].offset;
  }
  EXPECT_LE(worst_color, 6);
  RecordProperty("worst_plane_color_error", std::to_string(worst_color));
  // planes.glb: a textured material per plane (the texture from the fused colour).
  const tinygltf::Model glb = host::load_glb(*dir_ / "gt/planes.glb");
  EXPECT_EQ(glb.meshes.size(), set.planes.size());
  EXPECT_EQ(glb.textures.size(), set.planes.size());
  EXPECT_LE(set.planes.size(), rects.size() + 2) << "over-segmented";
  const size_t views = test::box_room_views(room_).size();
  for (const auto& p : set.planes) {  // frames that saw the plane: some, not all (it faces one way)
    EXPECT_GT(p.frames.size(), 0u) << "plane " << p.id;
    EXPECT_LT(p.frames.size(), views) << "plane " << p.id;
  }

  // Against the room's own plane mesh, with PlanarRecon's metrics.
  const host::SceneEval e = host::evaluate_scene({"room", *dir_ / "gt", *dir_ / "room_planes.ply"}, {});
  EXPECT_GE(e.geometry.fscore, 0.95);
  ASSERT_TRUE(e.segmentation.has_value());
  EXPECT_GT(e.segmentation->ri, 0.9);
  RecordProperty("fscore", std::to_string(e.geometry.fscore));
  RecordProperty("voi", std::to_string(e.segmentation->voi));
  RecordProperty("ri", std::to_string(e.segmentation->ri));
  RecordProperty("sc", std::to_string(e.segmentation->sc));
}

TEST_F(CliGt, BaselineIsScoredByEval) {
  auto r = run_cli(UNIPLANE_CLI, "--no-cache baseline ransac '" + (*dir_ / "scan") +
                                     "' --keep-world --iterations 200 --out '" + (*dir_ / "ransac") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_cli(UNIPLANE_CLI, "eval --pred '" + (*dir_ / "ransac") + "' --gt '" + (*dir_ / "room_planes.ply") +
                                "' --json '" + (*dir_ / "ransac.json") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(*dir_ / "ransac.json");
  const auto j = nlohmann::json::parse(in);
  // Sequential RANSAC with 0.25 m / 30° still puts the room's large faces on planes.
  EXPECT_GT(j["scenes"][0]["geometry"]["fscore"].get<double>(), 0.5) << r.output;
  const host::PlaneSet set = host::read_planes_json(*dir_ / "ransac/planes.json");
  EXPECT_GE(set.planes.size(), 6u);
}

// The same room in a tilted, shifted input world (its poses and gravity file moved by a rigid T): gt and the
// baseline build in the reader's z-up world but write in the input's own, so they score against the room's
// plane mesh moved by T; run.json keeps the alignment (world_from_input undoes T's tilt).
TEST_F(CliGt, OutputsAreInTheInputWorld) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      Eigen::AngleAxisd(0.5, Eigen::Vector3d(1, 0.3, 0).normalized()).toRotationMatrix();  // ~29°
  T.topRightCorner<3, 1>() = Eigen::Vector3d(2.0, -1.0, 0.7);
  // Rendered from the room's own views; the pose files then say T · pose.
  const std::vector<Eigen::Matrix4d> views = test::box_room_views(room_);
  const std::string scan = *dir_ / "tilted";
  test::write_seven_scenes_scan(scan, room_, views);
  for (size_t i = 0; i < views.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame-%06zu.pose.txt", i);
    std::ofstream pose(scan + name);
    pose << std::setprecision(17);
    const Eigen::Matrix4d p = T * views[i];
    for (int r = 0; r < 4; ++r) pose << p(r, 0) << " " << p(r, 1) << " " << p(r, 2) << " " << p(r, 3) << "\n";
  }
  const Eigen::Vector3d down = T.topLeftCorner<3, 3>() * Eigen::Vector3d(0, 0, -1);
  std::ofstream(scan + "/gravity-direction.txt") << down.x() << " " << down.y() << " " << down.z() << "\n";
  host::PlyMesh room = test::box_room_plane_mesh(room_);
  for (Eigen::Vector3d& v : room.vertices) v = (T * v.homogeneous()).head<3>();
  host::write_ply(*dir_ / "tilted_room.ply", room);

  auto r = run_cli(UNIPLANE_CLI, "--no-cache gt '" + scan + "' --out '" + (*dir_ / "tilted_gt") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const host::SceneEval gt =
      host::evaluate_scene({"room", *dir_ / "tilted_gt", *dir_ / "tilted_room.ply"}, {});
  EXPECT_GE(gt.geometry.fscore, 0.95);
  std::ifstream run_file(*dir_ / "tilted_gt/run.json");
  const nlohmann::json run = nlohmann::json::parse(run_file);
  EXPECT_EQ(run.at("frame"), "input world (the pose files' frame)");
  Eigen::Matrix4d w;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) w(i, j) = run.at("scene").at("world_from_input")[i][j].get<double>();
  EXPECT_GT(((w * T).topLeftCorner<3, 3>() * Eigen::Vector3d::UnitZ()).z(), std::cos(1 * M_PI / 180));
  // The raw TSDF mesh is in the input world too: its vertices lie near the moved room's surface.
  const host::GeometryMetrics mesh =
      host::evaluate_geometry(host::read_ply(*dir_ / "tilted_gt/tsdf_mesh.ply"), room, {});
  EXPECT_GT(mesh.prec, 0.9);

  r = run_cli(UNIPLANE_CLI, "--no-cache baseline ransac '" + scan + "' --iterations 200 --out '" +
                                (*dir_ / "tilted_ransac") + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const host::SceneEval ransac =
      host::evaluate_scene({"room", *dir_ / "tilted_ransac", *dir_ / "tilted_room.ply"}, {});
  EXPECT_GT(ransac.geometry.fscore, 0.5);
}

TEST_F(CliGt, BadInputFailsWithoutOutput) {
  auto r =
      run_cli(UNIPLANE_CLI, "--no-cache gt '" + (*dir_ / "nowhere") + "' --out '" + (*dir_ / "bad") + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("nowhere"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "bad/planes.json"));
  r = run_cli(UNIPLANE_CLI,
              "--no-cache gt '" + (*dir_ / "scan") + "' --out '" + (*dir_ / "bad") + "' --voxel 0");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--voxel"), std::string::npos) << r.output;
  // A corrupt depth image names the file.
  std::filesystem::copy(*dir_ / "scan", *dir_ / "corrupt", std::filesystem::copy_options::recursive);
  { std::ofstream(*dir_ / "corrupt/frame-000003.depth.png") << "not a png"; }
  r = run_cli(UNIPLANE_CLI,
              "--no-cache gt '" + (*dir_ / "corrupt") + "' --keep-world --out '" + (*dir_ / "bad") + "'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("frame-000003.depth.png"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(*dir_ / "bad/planes.json"));
}

}  // namespace
}  // namespace uniplane
