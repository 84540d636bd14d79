// The host pieces behind `uniplane reconstruct`'s outputs: rigid moves of plane sets and meshes, one plane
// file chosen by extension, the planes overlaid on a photo (exact pixel footprint of a square seen
// head-on, the blend, occlusion by a nearer plane, nothing from a plane behind the camera), the keyframes
// the previews pick, and where the bundled model is looked for.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <filesystem>
#include <random>

#include "engine/util/error.h"
#include "host/export/gltf.h"
#include "host/export/plane_file.h"
#include "host/export/planes_json.h"
#include "host/export/ply_reader.h"
#include "host/gt/plane_overlay.h"
#include "host/pipeline/default_weights.h"
#include "host/pipeline/reconstruction_previews.h"
#include "host/planes/plane_transform.h"
#include "host/planes/polygon_triangulation.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;

// A square of side `side` centred at `centre` with normal `normal` (any in-plane axes), meshed.
host::Plane square(int id, const Eigen::Vector3d& centre, const Eigen::Vector3d& normal, double side) {
  host::Plane p;
  p.id = id;
  p.normal = normal.normalized();
  p.offset = -p.normal.dot(centre);
  const Eigen::Vector3d u = p.normal.unitOrthogonal(), v = p.normal.cross(u);
  const double h = side / 2;
  p.polygons = {
      {centre - h * u - h * v, centre + h * u - h * v, centre + h * u + h * v, centre - h * u + h * v}};
  host::mesh_from_polygons(p);
  p.color = host::instance_color(id);
  return p;
}

Eigen::Matrix4d random_rigid(uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const Eigen::Quaterniond q = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  Eigen::Matrix4d m = Eigen::Matrix4d::Identity();
  m.topLeftCorner<3, 3>() = q.toRotationMatrix();
  m.topRightCorner<3, 1>() = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 3;
  return m;
}

TEST(PlaneTransform, MovesPlanesRigidlyAndBack) {
  host::PlaneSet set;
  set.planes.push_back(square(0, {0.5, -0.2, 1.0}, {0.1, 0.2, 1.0}, 0.7));
  set.planes.push_back(square(4, {-1.0, 2.0, 0.3}, {1.0, 0.0, 0.1}, 1.3));
  const Eigen::Matrix4d m = random_rigid(3);
  const host::PlaneSet moved = host::transform_plane_set(set, m);
  ASSERT_EQ(moved.planes.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const host::Plane &a = set.planes[i], &b = moved.planes[i];
    EXPECT_EQ(b.id, a.id);
    EXPECT_LT((b.normal - m.topLeftCorner<3, 3>() * a.normal).norm(), 1e-12);
    for (size_t k = 0; k < a.vertices.size(); ++k) {
      EXPECT_LT((b.vertices[k] - (m * a.vertices[k].homogeneous()).head<3>()).norm(), 1e-12);
      EXPECT_LT(std::abs(b.normal.dot(b.vertices[k]) + b.offset), 1e-12);  // still on its plane
    }
    EXPECT_LT((b.polygons[0][2] - (m * a.polygons[0][2].homogeneous()).head<3>()).norm(), 1e-12);
    EXPECT_NEAR(b.area(), a.area(), 1e-12);
  }
  const host::PlaneSet back = host::transform_plane_set(moved, m.inverse());
  EXPECT_NEAR(back.planes[1].offset, set.planes[1].offset, 1e-12);
  EXPECT_LT((back.planes[1].vertices[0] - set.planes[1].vertices[0]).norm(), 1e-12);

  host::PlyMesh mesh;
  mesh.vertices = {{1, 2, 3}, {-1, 0, 0.5}};
  mesh.labels = {0, -1};
  const host::PlyMesh mm = host::transform_mesh(mesh, m);
  EXPECT_LT((mm.vertices[1] - (m * mesh.vertices[1].homogeneous()).head<3>()).norm(), 1e-12);
  EXPECT_EQ(mm.labels, mesh.labels);

  Eigen::Matrix4d scaled = m;
  scaled.topLeftCorner<3, 3>() *= 1.1;
  EXPECT_THROW(host::transform_plane_set(set, scaled), Error);
  EXPECT_THROW(host::transform_mesh(mesh, scaled), Error);
}

TEST(PlaneFile, FormatByExtension) {
  test::TempDir dir("plane-file");
  host::PlaneSet set;
  set.planes.push_back(square(2, {0, 0, 1}, {0, 0, 1}, 1.0));
  set.planes.push_back(square(5, {1, 0, 0.5}, {1, 0, 0}, 0.5));
  host::write_plane_file(dir / "sub/a.glb", set);
  host::write_plane_file(dir / "a.PLY", set);
  host::write_plane_file(dir / "a.json", set);
  EXPECT_EQ(host::load_glb(dir / "sub/a.glb").meshes.size(), 2u);
  const host::PlyMesh ply = host::read_ply(dir / "a.PLY");
  EXPECT_EQ(host::vertex_plane_ids(ply, dir / "a.PLY").front(), 2);
  EXPECT_EQ(host::read_planes_json(dir / "a.json").planes.size(), 2u);
  EXPECT_TRUE(host::is_plane_file_path("x/y.Json"));
  EXPECT_FALSE(host::is_plane_file_path("x/out"));
  try {
    host::write_plane_file(dir / "a.obj", set);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("a.obj"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "a.obj"));
}

TEST(PlaneOverlay, FootprintBlendOcclusionAndBehind) {
  const int w = 81, h = 61;
  const cv::Mat photo(h, w, CV_8UC3, cv::Scalar(40, 80, 120));
  const Eigen::Matrix3d K = (Eigen::Matrix3d() << 50, 0, 40.25, 0, 50, 30.25, 0, 0, 1).finished();
  // Camera at the origin looking along +z (OpenCV axes): a 0.8 m square 2 m ahead, facing the camera,
  // spans 0.8 / 2 · 50 = 20 pixels from the principal point's 40.25 − 10: columns 30 to 49, rows 20 to 39.
  host::PlaneSet set;
  set.planes.push_back(square(1, {0, 0, 2}, {0, 0, -1}, 0.8));
  set.planes.push_back(square(7, {0, 0, -2}, {0, 0, 1}, 5.0));  // behind the camera
  const Eigen::Matrix4d pose = Eigen::Matrix4d::Identity();
  host::PlaneOverlayOptions o;
  o.outlines = false;
  const host::PlaneOverlay a = host::overlay_planes(photo, set, K, pose, o);
  EXPECT_EQ(a.covered, 400u);  // 20 x 20 pixel centres inside
  const auto c = host::instance_color(1);
  const cv::Vec3b inside = a.rgb.at<cv::Vec3b>(30, 40), outside = a.rgb.at<cv::Vec3b>(5, 5);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(inside[k], std::lround(0.5 * photo.at<cv::Vec3b>(0, 0)[k] + 0.5 * c[k]));
  EXPECT_EQ(outside, photo.at<cv::Vec3b>(5, 5));
  EXPECT_EQ(a.rgb.at<cv::Vec3b>(30, 30), inside);  // x = 30: the first column in the square
  EXPECT_EQ(a.rgb.at<cv::Vec3b>(30, 29), photo.at<cv::Vec3b>(30, 29));

  // A nearer, smaller square in front hides the middle; outlines draw the borders in full colour.
  set.planes.push_back(square(3, {0, 0, 1}, {0, 0, -1}, 0.2));  // 10 pixels
  const host::PlaneOverlay b = host::overlay_planes(photo, set, K, pose);
  const auto c3 = host::instance_color(3);
  const cv::Vec3b mid = b.rgb.at<cv::Vec3b>(30, 40);
  for (int k = 0; k < 3; ++k)
    EXPECT_EQ(mid[k], std::lround(0.5 * photo.at<cv::Vec3b>(0, 0)[k] + 0.5 * c3[k]));
  const cv::Vec3b border = b.rgb.at<cv::Vec3b>(30, 30);
  for (int k = 0; k < 3; ++k) EXPECT_EQ(border[k], c[k]);
  EXPECT_EQ(b.covered, 400u);

  // The same scene seen from a moved camera: the pose is honoured.
  Eigen::Matrix4d moved = Eigen::Matrix4d::Identity();
  moved(0, 3) = 0.4;  // 0.4 m right: the big square moves 10 pixels left
  const host::PlaneOverlay m = host::overlay_planes(photo, set, K, moved, o);
  EXPECT_EQ(m.rgb.at<cv::Vec3b>(38, 21), inside);  // columns 20 to 39 (row 38: below the small square)
  EXPECT_EQ(m.rgb.at<cv::Vec3b>(38, 19), photo.at<cv::Vec3b>(38, 19));
  EXPECT_EQ(m.rgb.at<cv::Vec3b>(38, 40), photo.at<cv::Vec3b>(38, 40));

  EXPECT_THROW(host::overlay_planes(cv::Mat(), set, K, pose), Error);
}

TEST(Previews, KeyframesSpreadOverTheFragmentsRun) {
  pipeline::ScenePlan plan;
  plan.plan.fragments.resize(3);
  plan.plan.fragments[0].frames = {0, 3, 6, 9};
  plan.plan.fragments[1].frames = {9, 12, 15};
  plan.plan.fragments[2].frames = {18, 21};
  pipeline::SceneReconstruction r;
  r.fragments.resize(2);
  r.fragments[0].fragment = 0;
  r.fragments[1].fragment = 1;
  EXPECT_EQ(pipeline::preview_keyframes(plan, r, 3), (std::vector<size_t>{0, 9, 15}));
  EXPECT_EQ(pipeline::preview_keyframes(plan, r, 1), (std::vector<size_t>{0}));
  EXPECT_EQ(pipeline::preview_keyframes(plan, r, 10), (std::vector<size_t>{0, 3, 6, 9, 12, 15}));
  EXPECT_TRUE(pipeline::preview_keyframes(plan, r, 0).empty());
}

TEST(DefaultWeights, LooksBesideTheExecutableAndInTheSourceTree) {
  const std::vector<std::string> c = pipeline::default_weights_candidates();
  ASSERT_EQ(c.size(), 3u);
  const fs::path exe = fs::read_symlink("/proc/self/exe");
  const fs::path prefix = exe.parent_path().parent_path();
  EXPECT_EQ(fs::path(c[0]), prefix / "share" / "uniplane" / "models" / pipeline::kBundledModelName);
  EXPECT_EQ(fs::path(c[1]), prefix / "models" / pipeline::kBundledModelName);
  EXPECT_EQ(fs::path(c[2]).filename(), pipeline::kBundledModelName);
  EXPECT_EQ(fs::path(c[2]).parent_path().filename(), "models");
  EXPECT_TRUE(fs::is_regular_file(fs::path(c[2]).parent_path().parent_path() / "CMakeLists.txt"));
  const std::string found = pipeline::default_weights_path();
  std::string want;
  for (const std::string& x : c)
    if (want.empty() && fs::is_regular_file(x)) want = x;
  EXPECT_EQ(found, want);
}

}  // namespace
}  // namespace uniplane
