// Training targets from a labelled plane mesh (host/training/mesh_targets.h) and real-scene samples
// (host/training/scene_samples.h):
//  - host only: a hand-built mesh of three planes (one too small) and voxels at known distances: the
//    nearest labelled vertex within 0.36 m wins (also where the nearest infinite plane is another one),
//    −1 beyond it, for unoccupied voxels and next to unlabelled vertices, min_plane_voxels drops the
//    small plane, ids are compact in increasing GT id; normal, offset and centre against hand-computed
//    doubles; the same targets from files written in another frame and moved back by a rigid transform;
//    the GT frame rule of run.json; missing and corrupt files fail naming the file;
//  - a `uniplane synth` scene, whose folder holds the exact planes_mesh.ply: the mesh targets of its
//    first fragment (96³ at 4 cm, every GT-occupied voxel) carry the exact fragment_targets plane on >= 95 %
//    of the voxels the exact rule labels; and a pipeline run (tiny network, keep by the truth) labelled
//    through the FragmentOutputs overload;
//  - the 7-Scenes sample (skipped when ../shared/data is absent): `uniplane gt`, then the targets of its
//    first fragment: most GT-occupied voxels get a plane, several planes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <tuple>

#include "engine/util/error.h"
#include "host/export/planes_json.h"
#include "host/export/ply_writer.h"
#include "host/synth/scene_writer.h"
#include "host/training/mesh_targets.h"
#include "host/training/scene_samples.h"
#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
namespace tr = host::training;

// ------------------------------------------------------------------------------ a hand-built mesh

// Planes in the aligned frame (voxel grid: origin 0, 0.1 m voxels):
//   A, id 7: z = 0.05, normal +z; vertices on a 0.1 m lattice over x 0..0.8, y 0..1.
//   B, id 3: x = 1.25, normal −x (n·x + d = −x + 1.25); vertices over y 0..1, z 0.25..1.05.
//   C, id 5: y = 1.55, two vertices only (two voxels near it: dropped at min_plane_voxels 3).
//   D, id 9: listed, no vertex. Unlabelled vertex at (0.5, 0.5, 0.6).
struct HandMesh {
  std::vector<tr::TargetPlane> planes{
      {7, {0, 0, 1}, -0.05}, {3, {-1, 0, 0}, 1.25}, {5, {0, 1, 0}, -1.55}, {9, {0, 0, -1}, 3.0}};
  std::vector<Eigen::Vector3d> vertices;
  std::vector<int> ids;
  HandMesh() {
    for (int i = 0; i <= 8; ++i)
      for (int j = 0; j <= 10; ++j) add({0.1 * i, 0.1 * j, 0.05}, 7);
    for (int j = 0; j <= 10; ++j)
      for (int k = 0; k <= 8; ++k) add({1.25, 0.1 * j, 0.25 + 0.1 * k}, 3);
    add({0.2, 1.55, 0.5}, 5);
    add({0.3, 1.55, 0.5}, 5);
    add({0.5, 0.5, 0.6}, -1);
  }
  void add(const Eigen::Vector3d& p, int id) {
    vertices.push_back(p);
    ids.push_back(id);
  }
};

struct HandVoxel {
  std::array<int32_t, 3> c;
  int gt_id;  // expected GT plane id, −1 none
  bool occupied = true;
};

// Positions are c · 0.1 m.
const std::vector<HandVoxel> kHandVoxels = {
    {{4, 5, 3}, 7},          // 0.25 m above A's vertex below
    {{4, 5, 4}, 7},          // 0.35 m: inside 0.36 m
    {{2, 2, 2}, 7},          // 0.15 m
    {{4, 5, 5}, -1},         // A 0.45 m, B 0.85 m: beyond
    {{10, 5, 6}, 3},         // B 0.255 m, A 0.585 m
    {{11, 3, 8}, 3},         // B 0.158 m
    {{11, 5, 1}, 3},         // B's vertex 0.212 m, A's 0.304 m, though A's infinite plane is nearer (0.05 m)
    {{5, 5, 6}, -1},         // on the unlabelled vertex; A 0.55 m, B 0.75 m
    {{3, 3, 1}, -1, false},  // 0.05 m above A but not GT-occupied
    {{2, 15, 5}, -1},        // near C only: C has 2 voxels < min_plane_voxels
    {{3, 15, 5}, -1},
};

ops::FragmentGrid hand_grid() {
  ops::FragmentGrid g;
  g.origin = {0, 0, 0};
  g.dims = {16, 16, 16};
  g.voxel_size = 0.1;
  return g;
}

std::vector<ops::OccupancyLevel> hand_occupancy() {
  ops::OccupancyLevel l;
  l.stride = 1;
  l.voxel_size = 0.1;
  l.dims = {16, 16, 16};
  for (const auto& v : kHandVoxels)
    if (v.occupied) l.coords.push_back(v.c);
  std::sort(l.coords.begin(), l.coords.end(), [](const auto& a, const auto& b) {
    return std::make_tuple(a[2], a[1], a[0]) < std::make_tuple(b[2], b[1], b[0]);
  });
  return {l};
}

tr::LevelVoxels hand_finest() {
  tr::LevelVoxels f;
  for (const auto& v : kHandVoxels) f.coords.push_back(v.c);
  return f;
}

tr::MeshTargetOptions hand_options() {
  tr::MeshTargetOptions o;
  o.min_plane_voxels = 3;
  return o;
}

// Every field against hand-computed doubles (float storage: 1e-5).
void expect_hand_targets(const tr::FragmentTargets& t) {
  ASSERT_EQ(t.num_planes, 2);
  EXPECT_EQ(t.scene_plane, (std::vector<int>{3, 7}));  // compact: B (id 3) = 0, A (id 7) = 1
  ASSERT_EQ(t.plane.size(), kHandVoxels.size());
  std::map<int, Eigen::Vector3d> centroid{{3, Eigen::Vector3d::Zero()}, {7, Eigen::Vector3d::Zero()}};
  std::map<int, int> members;
  for (const auto& v : kHandVoxels)
    if (v.gt_id >= 0) {
      centroid.at(v.gt_id) += 0.1 * Eigen::Vector3d(v.c[0], v.c[1], v.c[2]);
      ++members[v.gt_id];
    }
  EXPECT_EQ(members[7], 3);
  EXPECT_EQ(members[3], 3);
  for (auto& [id, c] : centroid) c /= members[id];
  EXPECT_NEAR((t.plane_centre[0] - centroid[3]).norm(), 0, 1e-9);
  EXPECT_NEAR((t.plane_centre[1] - centroid[7]).norm(), 0, 1e-9);
  for (size_t i = 0; i < kHandVoxels.size(); ++i) {
    const HandVoxel& v = kHandVoxels[i];
    SCOPED_TRACE("voxel " + std::to_string(i));
    const Eigen::Vector3d x = 0.1 * Eigen::Vector3d(v.c[0], v.c[1], v.c[2]);
    const Eigen::Vector3f n(t.normal[3 * i], t.normal[3 * i + 1], t.normal[3 * i + 2]);
    const Eigen::Vector3f c(t.center[3 * i], t.center[3 * i + 1], t.center[3 * i + 2]);
    if (v.gt_id < 0) {
      EXPECT_EQ(t.plane[i], -1);
      EXPECT_EQ(n.norm(), 0.0f);
      EXPECT_EQ(t.offset[i], 0.0f);
      EXPECT_EQ(c.norm(), 0.0f);
      continue;
    }
    ASSERT_EQ(t.plane[i], v.gt_id == 3 ? 0 : 1);
    const Eigen::Vector3d normal = v.gt_id == 3 ? Eigen::Vector3d(-1, 0, 0) : Eigen::Vector3d(0, 0, 1);
    const double signed_distance = v.gt_id == 3 ? 1.25 - x.x() : x.z() - 0.05;
    EXPECT_NEAR((n.cast<double>() - normal).norm(), 0, 1e-5);
    EXPECT_NEAR(t.offset[i], -signed_distance / 0.12, 1e-5);
    EXPECT_NEAR((c.cast<double>() - (centroid[v.gt_id] - x)).norm(), 0, 1e-5);
  }
  ASSERT_EQ(t.occupancy.size(), 1u);
  for (size_t i = 0; i < kHandVoxels.size(); ++i)
    EXPECT_EQ(t.occupancy[0][i], kHandVoxels[i].occupied ? 1.0f : 0.0f);
}

// The hand mesh written as `uniplane gt` writes it, in the frame x_gt = T⁻¹ · x_aligned.
void write_hand_files(const std::string& dir, const Eigen::Matrix4d& aligned_from_gt) {
  fs::create_directories(dir);
  const HandMesh m;
  const Eigen::Matrix4d gt_from_aligned = aligned_from_gt.inverse();
  const Eigen::Matrix3d R = gt_from_aligned.topLeftCorner<3, 3>();
  const Eigen::Vector3d t = gt_from_aligned.topRightCorner<3, 1>();
  host::PlyMesh ply;
  for (const auto& v : m.vertices) ply.vertices.push_back(R * v + t);
  ply.labels = m.ids;
  host::write_ply(dir + "/planes_mesh.ply", ply);
  host::PlaneSet set;
  for (const auto& p : m.planes) {
    host::Plane q;
    q.id = p.id;
    q.normal = R * p.normal;
    q.offset = p.offset - q.normal.dot(t);
    set.planes.push_back(q);
  }
  host::write_planes_json(dir + "/planes.json", set);
}

Eigen::Matrix4d some_rigid_transform() {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() = Eigen::AngleAxisd(1.1, Eigen::Vector3d(0.3, -0.5, 0.8).normalized()).matrix();
  T.topRightCorner<3, 1>() = Eigen::Vector3d(0.7, -2.1, 1.3);
  return T;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(MeshTargetsHost, NearestLabelledVertexWithinTheRadius) {
  const HandMesh m;
  const tr::PlaneMeshGT gt = tr::make_plane_mesh_gt(m.planes, m.vertices, m.ids, "hand mesh");
  EXPECT_EQ(gt.points.size(), m.vertices.size() - 1);  // the unlabelled vertex is left out
  const tr::LevelVoxels fine = hand_finest();
  const tr::FragmentTargets t =
      tr::mesh_fragment_targets(gt, hand_grid(), fine, {fine}, hand_occupancy(), hand_options());
  expect_hand_targets(t);

  // A smaller radius turns the 0.35 m voxel away; min_plane_voxels 1 keeps C (compact ids 3, 5, 7).
  tr::MeshTargetOptions o = hand_options();
  o.max_distance_m = 0.3;
  EXPECT_EQ(tr::mesh_fragment_targets(gt, hand_grid(), fine, {}, hand_occupancy(), o).plane[1], -1);
  o = hand_options();
  o.min_plane_voxels = 1;
  const tr::FragmentTargets all = tr::mesh_fragment_targets(gt, hand_grid(), fine, {}, hand_occupancy(), o);
  EXPECT_EQ(all.scene_plane, (std::vector<int>{3, 5, 7}));
  EXPECT_EQ(all.plane[9], 1);
  EXPECT_EQ(all.plane[0], 2);
  // Without require_occupied the unoccupied voxel next to A gets A.
  o.require_occupied = false;
  EXPECT_EQ(tr::mesh_fragment_targets(gt, hand_grid(), fine, {}, hand_occupancy(), o).plane[8], 2);
}

TEST(MeshTargetsHost, FilesInAnotherFrameGiveTheSameTargets) {
  test::TempDir tmp("mesh-targets-files");
  const Eigen::Matrix4d T = some_rigid_transform();
  write_hand_files(tmp / "gt", T);
  const tr::PlaneMeshGT gt = tr::load_plane_mesh_gt(tmp / "gt", T);
  ASSERT_EQ(gt.planes.size(), 4u);
  EXPECT_EQ(gt.planes[0].id, 3);  // increasing id
  EXPECT_NEAR((gt.planes[0].normal - Eigen::Vector3d(-1, 0, 0)).norm(), 0, 1e-9);
  EXPECT_NEAR(gt.planes[0].offset, 1.25, 1e-9);
  const tr::LevelVoxels fine = hand_finest();
  expect_hand_targets(
      tr::mesh_fragment_targets(gt, hand_grid(), fine, {fine}, hand_occupancy(), hand_options()));
  // Read without the transform, the planes are elsewhere: the targets differ.
  const tr::PlaneMeshGT raw = tr::load_plane_mesh_gt(tmp / "gt", Eigen::Matrix4d::Identity());
  EXPECT_NE(tr::mesh_fragment_targets(raw, hand_grid(), fine, {}, hand_occupancy(), hand_options()).plane,
            tr::mesh_fragment_targets(gt, hand_grid(), fine, {}, hand_occupancy(), hand_options()).plane);
}

TEST(MeshTargetsHost, GtFrameFromRunJson) {
  test::TempDir tmp("mesh-targets-frame");
  host::WorldAlignment a;
  a.world_from_input = some_rigid_transform();
  const std::string dir = tmp / "gt";
  fs::create_directories(dir);
  // No run.json: the input world.
  EXPECT_TRUE(tr::gt_frame_to_aligned(dir, a).isApprox(a.world_from_input));
  auto write = [&](const std::string& text) { std::ofstream(dir + "/run.json") << text; };
  write("{\"frame\": \"input world (the pose files' frame)\"}");
  EXPECT_TRUE(tr::gt_frame_to_aligned(dir, a).isApprox(a.world_from_input));
  // `uniplane gt` today: the files in its own aligned world, its alignment in scene.world_from_input.
  Eigen::Matrix4d gt_from_input = Eigen::Matrix4d::Identity();
  gt_from_input.topLeftCorner<3, 3>() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitX()).matrix();
  gt_from_input(2, 3) = 1.5;
  nlohmann::json m = nlohmann::json::array();
  for (int r = 0; r < 4; ++r)
    m.push_back({gt_from_input(r, 0), gt_from_input(r, 1), gt_from_input(r, 2), gt_from_input(r, 3)});
  write(nlohmann::json{{"command", "gt"}, {"scene", {{"world_from_input", m}}}}.dump());
  EXPECT_TRUE(tr::gt_frame_to_aligned(dir, a).isApprox(a.world_from_input * gt_from_input.inverse(), 1e-12));
  // Same alignment in both: the identity.
  host::WorldAlignment same;
  same.world_from_input = gt_from_input;
  EXPECT_TRUE(tr::gt_frame_to_aligned(dir, same).isApprox(Eigen::Matrix4d::Identity(), 1e-12));
  for (const char* bad : {"{not json", R"({"frame": "camera"})", R"({"command": "gt"})",
                          R"({"world_from_input": [[1, 0], [0, 1]]})"}) {
    write(bad);
    EXPECT_NE(error_of([&] { tr::gt_frame_to_aligned(dir, a); }).find("run.json"), std::string::npos) << bad;
  }
}

TEST(MeshTargetsHost, BadFilesAreRefusedNamingTheFile) {
  test::TempDir tmp("mesh-targets-bad");
  const Eigen::Matrix4d I = Eigen::Matrix4d::Identity();
  const std::string dir = tmp / "gt";
  fs::create_directories(dir);
  auto expect_error = [&](const std::string& must_hold, const std::string& what) {
    const std::string e = error_of([&] { tr::load_plane_mesh_gt(dir, I); });
    EXPECT_NE(e.find(must_hold), std::string::npos) << what << ": " << e;
  };
  expect_error("planes_mesh.ply", "missing mesh");
  write_hand_files(dir, I);
  fs::remove(dir + "/planes.json");
  expect_error("planes.json", "missing planes.json");
  write_hand_files(dir, I);

  // A PLY without plane ids.
  host::PlyMesh plain;
  plain.vertices = HandMesh().vertices;
  host::write_ply(dir + "/planes_mesh.ply", plain);
  expect_error("planes_mesh.ply: the PLY has no plane ids", "no ids");
  // Every vertex unlabelled.
  plain.labels.assign(plain.vertices.size(), -1);
  host::write_ply(dir + "/planes_mesh.ply", plain);
  expect_error("no labelled vertex", "all −1");
  // A vertex id planes.json does not list.
  plain.labels.assign(plain.vertices.size(), 7);
  plain.labels[4] = 42;
  host::write_ply(dir + "/planes_mesh.ply", plain);
  expect_error("vertex 4 has plane id 42", "unknown id");
  // A non-finite coordinate (written by hand: the writer refuses it).
  std::ofstream(dir + "/planes_mesh.ply")
      << "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nproperty float z\n"
         "property int plane_id\nend_header\n0 0 0.05 7\n0 nan 0.05 7\n";
  expect_error("planes_mesh.ply: vertex 1 has a non-finite coordinate", "NaN vertex");
  // A truncated binary body.
  host::write_ply(dir + "/planes_mesh.ply", plain);
  fs::resize_file(dir + "/planes_mesh.ply", fs::file_size(dir + "/planes_mesh.ply") - 7);
  expect_error("truncated", "truncated");
  // A non-rigid transform.
  write_hand_files(dir, I);
  Eigen::Matrix4d scaled = I;
  scaled(0, 0) = 2;
  EXPECT_NE(error_of([&] { tr::load_plane_mesh_gt(dir, scaled); }).find("rigid"), std::string::npos);
  // Hand-built planes with a bad normal; bad options.
  const HandMesh m;
  auto planes = m.planes;
  planes[1].normal = {0, 0, 2};
  EXPECT_NE(error_of([&] { tr::make_plane_mesh_gt(planes, m.vertices, m.ids, "hand"); }).find("plane 3"),
            std::string::npos);
  const tr::PlaneMeshGT gt = tr::make_plane_mesh_gt(m.planes, m.vertices, m.ids, "hand");
  tr::MeshTargetOptions o;
  o.max_distance_m = 0;
  EXPECT_THROW(tr::mesh_fragment_targets(gt, hand_grid(), hand_finest(), {}, hand_occupancy(), o), Error);
  o = {};
  EXPECT_THROW(tr::mesh_fragment_targets(gt, hand_grid(), hand_finest(), {}, {}, o), Error);  // no truth
}

// ------------------------------------------------------------------------ a written synth scene

class MeshTargets : public test::VkTest {};

// Every GT-occupied voxel of the fragment as its level (finest last).
std::vector<tr::LevelVoxels> occupied_levels(const std::vector<ops::OccupancyLevel>& occupancy) {
  std::vector<tr::LevelVoxels> levels;
  for (const auto& l : occupancy) levels.push_back({l.stride, l.coords});
  std::sort(levels.begin(), levels.end(), [](const auto& a, const auto& b) { return a.stride > b.stride; });
  return levels;
}

TEST_F(MeshTargets, SynthSceneAgreesWithTheExactPlanes) {
  test::TempDir tmp("mesh-targets-synth");
  const std::string dir = tmp / "scene";
  constexpr uint64_t kSeed = 7;  // a first fragment with 10 exact planes
  host::synth::SynthWriteOptions wo;
  wo.frames = 90;
  wo.width = 128;
  wo.height = 96;
  wo.render.color_samples = 1;
  wo.scene.texture_size = 64;
  host::synth::write_synth_scene(ctx(), dir, kSeed, wo);
  const host::synth::SynthScene scene = host::synth::generate_scene(kSeed, wo.scene);

  host::FragmentConfig fc;
  fc.keep_partial_tail = true;
  const tr::TrainableScene ts = tr::plan_trainable_scene(dir, dir, {}, fc);
  ASSERT_TRUE(ts.plan.scene.alignment.world_from_input.isIdentity()) << "a synth scene is z-up as written";
  ASSERT_FALSE(ts.fragments.empty());
  const host::Fragment& frag = ts.plan.plan.fragments[ts.fragments.front()];
  const tr::RealFragmentSample s = tr::real_fragment_sample(ctx(), ts.plan.scene, frag, ts.gt, 64, 48);
  EXPECT_EQ(s.fragment, frag.id);
  EXPECT_GE(s.gt_planes_in_volume, 3);
  ASSERT_EQ(s.inputs.occupancy.size(), 3u);
  const std::vector<tr::LevelVoxels> levels = occupied_levels(s.inputs.occupancy);
  const tr::FragmentTargets mesh =
      tr::mesh_fragment_targets(ts.gt, s.inputs.grid, levels.back(), levels, s.inputs.occupancy);
  const tr::FragmentTargets exact =
      tr::fragment_targets(scene, s.inputs.grid, levels.back(), levels, s.inputs.occupancy);
  int64_t exact_labelled = 0, agree = 0, mesh_labelled = 0;
  for (size_t v = 0; v < mesh.plane.size(); ++v) {
    mesh_labelled += mesh.plane[v] >= 0;
    if (exact.plane[v] < 0) continue;
    ++exact_labelled;
    agree += mesh.plane[v] >= 0 &&
             mesh.scene_plane[size_t(mesh.plane[v])] == exact.scene_plane[size_t(exact.plane[v])];
  }
  const double occupied = double(levels.back().coords.size());
  std::printf(
      "synth seed %llu fragment %d: %zu GT-occupied voxels, exact labels %lld (%d planes), mesh "
      "labels %lld (%d planes), agreement on exact-labelled voxels %.4f\n",
      (unsigned long long)kSeed, frag.id, levels.back().coords.size(), (long long)exact_labelled,
      exact.num_planes, (long long)mesh_labelled, mesh.num_planes,
      double(agree) / double(std::max<int64_t>(exact_labelled, 1)));
  ASSERT_GT(exact_labelled, 1000);
  EXPECT_GE(exact.num_planes, 5);
  EXPECT_GE(double(agree), 0.95 * double(exact_labelled));
  EXPECT_GE(double(mesh_labelled), double(exact_labelled));  // 0.36 m reaches beyond the 1-voxel band
  EXPECT_GE(double(mesh_labelled), 0.9 * occupied);
  for (size_t l = 0; l < levels.size(); ++l)
    for (float x : mesh.occupancy[l]) ASSERT_EQ(x, 1.0f);  // every voxel given is GT-occupied

  // A pipeline run on a tiny fragment of the same scene, kept by the truth, labelled via its outputs.
  host::FragmentConfig tiny_fc = fc;
  tiny_fc.volume_voxels = {24, 24, 24};
  tiny_fc.voxel_size_m = 0.16;
  const tr::TrainableScene tiny = tr::plan_trainable_scene(dir, dir, {}, tiny_fc);
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx(), 3);
  const auto& bc = model.config().backbone;
  const tr::RealFragmentSample ts0 =
      tr::real_fragment_sample(ctx(), tiny.plan.scene, tiny.plan.plan.fragments[tiny.fragments.front()],
                               tiny.gt, int(bc.width), int(bc.height));
  pipeline::RunOptions ro;
  ro.mode = pipeline::PipelineMode::train;
  ro.keep_by_truth = true;
  const pipeline::FragmentOutputs y = pipeline::run_fragment(ctx(), model, ts0.inputs, ro);
  const tr::FragmentTargets t = tr::mesh_fragment_targets(tiny.gt, ts0.inputs, y);
  ASSERT_EQ(t.occupancy.size(), y.levels.size());
  ASSERT_EQ(t.plane.size(), size_t(y.levels.back().voxels.size()));
  ASSERT_EQ(t.offset.size(), t.plane.size());
  int64_t labelled = 0, occupied_fine = 0;
  for (size_t v = 0; v < t.plane.size(); ++v) {
    occupied_fine += t.occupancy.back()[v] == 1.0f;
    if (t.plane[v] >= 0) {
      ++labelled;
      EXPECT_EQ(t.occupancy.back()[v], 1.0f) << "a labelled voxel is GT-occupied";
    }
  }
  EXPECT_GE(t.num_planes, 2);
  EXPECT_GE(double(labelled), 0.9 * double(occupied_fine));
}

TEST_F(MeshTargets, SceneWithoutDepthOrPlanesIsRefused) {
  const HandMesh m;
  const tr::PlaneMeshGT gt = tr::make_plane_mesh_gt(m.planes, m.vertices, m.ids, "hand mesh");
  pipeline::ScenePlan plan;
  plan.scene.root = "/data/some-scene";
  EXPECT_NE(error_of([&] { tr::trainable_fragments(plan, gt); }).find("/data/some-scene"), std::string::npos);
  plan.scene.depth_width = plan.scene.depth_height = 8;
  EXPECT_NE(error_of([&] { tr::trainable_fragments(plan, gt); }).find("no fragment"), std::string::npos);
  host::Fragment far;
  far.frustums.min = far.frustums.max = Eigen::Vector3d::Zero();
  far.volume.origin_voxels = Eigen::Vector3i::Zero();
  far.volume.origin_m = Eigen::Vector3d(50, 50, 50);
  far.volume_voxels = {8, 8, 8};
  far.voxel_size_m = 0.1;
  plan.plan.fragments.push_back(far);
  EXPECT_NE(error_of([&] { tr::trainable_fragments(plan, gt); }).find("no fragment volume holds a GT plane"),
            std::string::npos);
  host::Fragment near = far;
  near.volume.origin_m = Eigen::Vector3d(0, 0, 0);
  plan.plan.fragments.push_back(near);
  EXPECT_EQ(tr::trainable_fragments(plan, gt), (std::vector<size_t>{1}));
  EXPECT_NE(
      error_of([&] { tr::real_fragment_sample(ctx(), host::Scene{}, near, gt, 64, 48); }).find("no depth"),
      std::string::npos);
}

// ------------------------------------------------------------------------------ 7-Scenes sample

TEST_F(MeshTargets, SevenScenesFirstFragment) {
  const std::string scene = UNIPLANE_SHARED_DATA_DIR "/7scenes-redkitchen-50";
  if (!fs::is_directory(scene)) GTEST_SKIP() << scene << " is absent";
  test::TempDir tmp("mesh-targets-7scenes");
  const std::string gt_dir = tmp / "gt";
  const test::CliResult r = test::run_cli(UNIPLANE_CLI, "--validation --no-cache gt '" + scene + "' --out '" +
                                                            gt_dir + "' --no-color --voxel 0.04");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;

  host::FragmentConfig fc;
  fc.keep_partial_tail = true;  // 50 frames: 3 keyframes, one partial fragment
  const tr::TrainableScene ts = tr::plan_trainable_scene(scene, gt_dir, {}, fc);
  ASSERT_FALSE(ts.fragments.empty());
  const host::Fragment& frag = ts.plan.plan.fragments[ts.fragments.front()];
  const tr::RealFragmentSample s = tr::real_fragment_sample(ctx(), ts.plan.scene, frag, ts.gt, 64, 48);
  const std::vector<tr::LevelVoxels> levels = occupied_levels(s.inputs.occupancy);
  const tr::FragmentTargets t =
      tr::mesh_fragment_targets(ts.gt, s.inputs.grid, levels.back(), levels, s.inputs.occupancy);
  int64_t labelled = 0;
  for (int k : t.plane) labelled += k >= 0;
  const double fraction = double(labelled) / double(std::max<size_t>(t.plane.size(), 1));
  std::printf(
      "7-Scenes redkitchen-50 fragment %d: %zu GT planes, %zu GT-occupied voxels, %lld labelled "
      "(%.4f), %d planes\n",
      frag.id, ts.gt.planes.size(), t.plane.size(), (long long)labelled, fraction, t.num_planes);
  ASSERT_GT(t.plane.size(), 5000u);
  EXPECT_GE(fraction, 0.85);
  EXPECT_GE(t.num_planes, 6);

  // The frame matters: `uniplane gt` writes the input world; the same files taken as if they were already
  // in the engine's aligned z-up world (7-Scenes is not z-up) label few voxels.
  const tr::PlaneMeshGT wrong = tr::load_plane_mesh_gt(gt_dir, Eigen::Matrix4d::Identity());
  int64_t wrong_labelled = 0;
  for (int k : tr::mesh_fragment_targets(wrong, s.inputs.grid, levels.back(), {}, s.inputs.occupancy).plane)
    wrong_labelled += k >= 0;
  std::printf("the same GT in the wrong frame: %lld labelled\n", (long long)wrong_labelled);
  EXPECT_LT(double(wrong_labelled), 0.5 * double(labelled));
}

}  // namespace
}  // namespace uniplane
