// pipeline::reconstruct_scene, the library form of `uniplane detect`, on a tiny rendered room with random
// weights of the tiny network: progress and online callbacks fire per fragment, the planes come back in the
// input's own world frame (a tilted up vector and a floor shift make world_from_input far from the
// identity, and world_from_input takes every vertex into the fragment volumes), write_reconstruction writes
// every file, and a missing scene folder is an Error naming it. The RGB-only peer (neuralrecon_ransac) runs
// on the same room.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>

#include "engine/util/error.h"
#include "host/export/gltf.h"
#include "host/export/planes_json.h"
#include "host/pipeline/neuralrecon_ransac.h"
#include "host/pipeline/scene_reconstruction.h"
#include "host/synth/scene_writer.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;

class SceneReconstructionTest : public test::VkTest {
 protected:
  // A 64x48 room of 150 frames (the tiny backbone's input size: no resize).
  std::string write_scene(const test::TempDir& dir) {
    host::synth::SynthWriteOptions o;
    o.frames = 150;
    o.width = 64;
    o.height = 48;
    o.render.color_samples = 1;
    o.render.shadows = false;
    o.scene.texture_size = 64;
    const std::string scene = dir / "scene";
    host::synth::write_synth_scene(ctx(), scene, 11, o);
    return scene;
  }

  static pipeline::ReconstructOptions options() {
    pipeline::ReconstructOptions o;
    o.read.up = Eigen::Vector3d(0.3, -0.2, 1.0);    // a 20° tilt of the input world ...
    o.read.floor = host::FloorMode::camera_height;  // ... and a vertical shift of about 2.5 m
    o.read.assumed_camera_height_m = 4.0;
    o.max_fragments = 2;
    o.seed = 5;
    return o;
  }
};

// Inside the bounding box of the fragment volumes (aligned frame), with a margin: a plane's outline is its
// voxels projected onto its fitted plane, which random weights may tilt away from the voxels, and a plane
// seen by two fragments has its hull over both.
bool inside_the_volumes(const Eigen::Vector3d& aligned,
                        const std::vector<pipeline::FragmentReport>& fragments) {
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
  for (const auto& f : fragments) {
    const Eigen::Vector3d o(f.volume_origin[0], f.volume_origin[1], f.volume_origin[2]);
    lo = lo.cwiseMin(o);
    hi = hi.cwiseMax(o + Eigen::Vector3d(f.volume_size[0], f.volume_size[1], f.volume_size[2]));
  }
  return (aligned.array() >= lo.array() - 0.5).all() && (aligned.array() <= hi.array() + 0.5).all();
}

TEST_F(SceneReconstructionTest, PlanesInTheInputFrameWithCallbacksAndFiles) {
  test::TempDir dir("reconstruct-synth");
  const std::string scene = write_scene(dir);
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx(), 3);

  pipeline::ReconstructOptions o = options();
  std::vector<pipeline::FragmentProgress> progress;
  std::vector<host::PlaneSet> online;
  o.progress = [&](const pipeline::FragmentProgress& p) { progress.push_back(p); };
  o.on_fragment = [&](const host::PlaneSet& s) { online.push_back(s); };
  const pipeline::SceneReconstruction r = pipeline::reconstruct_scene(ctx(), model, scene, o);

  ASSERT_GE(r.fragments_planned, 2u);
  ASSERT_EQ(progress.size(), 2u);
  for (size_t i = 0; i < progress.size(); ++i) {
    EXPECT_EQ(progress[i].index, i);
    EXPECT_EQ(progress[i].total, 2u);
    EXPECT_FALSE(progress[i].skipped);
    EXPECT_GT(progress[i].detection.voxels, 0);
    EXPECT_NE(pipeline::fragment_progress_line(progress[i]).find("fragment " + std::to_string(i + 1) + "/2"),
              std::string::npos);
  }
  EXPECT_EQ(progress.back().eta_s, 0.0);
  ASSERT_EQ(r.fragments.size(), 2u);
  EXPECT_EQ(r.frames, 150u);

  // The alignment is far from the identity: a tilt and a shift.
  const Eigen::Matrix4d& w = r.world_from_input;
  EXPECT_LT(w(2, 2), std::cos(10 * M_PI / 180));
  EXPECT_GT(std::abs(w(2, 3)), 1.5);
  ASSERT_FALSE(r.planes.planes.empty()) << "random weights gave no plane; the frame check needs one";
  size_t outside_untransformed = 0;

  for (const host::Plane& p : r.planes.planes) {
    ASSERT_FALSE(p.vertices.empty());
    for (const Eigen::Vector3d& v : p.vertices) {
      const Eigen::Vector3d a = (w * v.homogeneous()).head<3>();
      EXPECT_TRUE(inside_the_volumes(a, r.fragments)) << "plane " << p.id << " vertex " << v.transpose();
      EXPECT_LT(std::abs(p.normal.dot(v) + p.offset), 0.02);  // the plane equation is in the same frame
      outside_untransformed += !inside_the_volumes(v, r.fragments);
    }
  }
  EXPECT_GT(outside_untransformed, 0u);  // the check above tells the two frames apart

  // The online set after the last fragment is the final export.
  ASSERT_EQ(online.size(), 2u);
  ASSERT_EQ(online.back().planes.size(), r.planes.planes.size());
  for (size_t i = 0; i < r.planes.planes.size(); ++i) {
    EXPECT_EQ(online.back().planes[i].id, r.planes.planes[i].id);
    EXPECT_LT((online.back().planes[i].normal - r.planes.planes[i].normal).norm(), 1e-12);
  }

  const std::string out = dir / "out";
  const pipeline::ReconstructionFiles files = pipeline::write_reconstruction(out, r, {{"command", "test"}});
  for (const std::string& f :
       {files.planes_json, files.planes_glb, files.planes_mesh, files.planes_png, files.run_json})
    EXPECT_TRUE(fs::is_regular_file(f)) << f;
  EXPECT_EQ(host::read_planes_json(files.planes_json).planes.size(), r.planes.planes.size());
  EXPECT_EQ(host::load_glb(files.planes_glb).meshes.size(), r.planes.planes.size());
  std::ifstream run_file(files.run_json);
  const nlohmann::json run = nlohmann::json::parse(run_file);
  EXPECT_EQ(run.at("command"), "test");
  EXPECT_EQ(run.at("planes").get<size_t>(), r.planes.planes.size());
  EXPECT_EQ(run.at("fragments").size(), 2u);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) EXPECT_EQ(run.at("world_from_input")[i][j].get<double>(), w(i, j));
}

// The RGB-only peer on the same room: the occupied voxels of both fragments on one grid (a cell counts
// once), inside the fragment volumes (aligned frame); planes, if RANSAC finds any in the random network's
// scattered voxels, by their cells once world_from_input takes them there. (RANSAC on a structured cloud:
// voxel_ransac_test.)
TEST_F(SceneReconstructionTest, NeuralReconRansacOnTheOccupiedVoxels) {
  test::TempDir dir("neuralrecon-ransac");
  const std::string scene = write_scene(dir);
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx(), 3);
  const pipeline::ReconstructOptions ro = options();
  pipeline::NeuralReconRansacOptions o;
  o.read = ro.read;
  o.max_fragments = 2;
  o.occupancy_threshold = 0.2;
  o.ransac.min_proposal_vertices = 20;
  size_t occupied_sum = 0, calls = 0;
  o.progress = [&](size_t index, size_t total, size_t occupied, size_t cells) {
    EXPECT_EQ(index, calls++);
    EXPECT_EQ(total, 2u);
    occupied_sum += occupied;
    EXPECT_LE(cells, occupied_sum);
  };
  const pipeline::NeuralReconRansac r = pipeline::neuralrecon_ransac(ctx(), model, scene, o);
  EXPECT_EQ(calls, 2u);
  EXPECT_EQ(r.fragments_run, 2u);
  ASSERT_EQ(r.fragment_grids.size(), 2u);
  ASSERT_GT(r.cloud.size(), 100u);
  EXPECT_LE(r.cloud.size(), occupied_sum);
  std::set<std::array<long, 3>> cells;
  for (const Eigen::Vector3d& p : r.cloud) {
    cells.insert({std::lround(p.x() / 0.04), std::lround(p.y() / 0.04), std::lround(p.z() / 0.04)});
    bool inside = false;
    for (const ops::FragmentGrid& g : r.fragment_grids) {
      const Eigen::Vector3d lo(g.origin[0], g.origin[1], g.origin[2]);
      const Eigen::Vector3d hi = lo + g.voxel_size * Eigen::Vector3d(g.dims[0], g.dims[1], g.dims[2]);
      inside = inside || ((p.array() >= lo.array()).all() && (p.array() < hi.array()).all());
    }
    EXPECT_TRUE(inside) << p.transpose();
  }
  EXPECT_EQ(cells.size(), r.cloud.size());
  ASSERT_EQ(r.cloud_plane.size(), r.cloud.size());
  EXPECT_GT(std::abs(r.world_from_input(2, 3)), 1.5);
  for (const host::Plane& p : r.planes.planes) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(1e300), hi = -lo;
    size_t members = 0;
    for (size_t i = 0; i < r.cloud.size(); ++i)
      if (r.cloud_plane[i] == p.id) lo = lo.cwiseMin(r.cloud[i]), hi = hi.cwiseMax(r.cloud[i]), ++members;
    EXPECT_GE(members, 20u) << "plane " << p.id;
    for (const Eigen::Vector3d& v : p.vertices) {
      const Eigen::Vector3d a = (r.world_from_input * v.homogeneous()).head<3>();
      EXPECT_TRUE((a.array() >= lo.array() - 0.26).all() && (a.array() <= hi.array() + 0.26).all())
          << "plane " << p.id << " vertex " << a.transpose();
    }
  }
}

TEST_F(SceneReconstructionTest, MissingSceneIsAnErrorNamingIt) {
  test::TempDir dir("reconstruct-missing");
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx(), 3);
  const std::string missing = dir / "nosuch";
  try {
    pipeline::reconstruct_scene(ctx(), model, missing, options());
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uniplane
