// Per-fragment training targets (host/training/fragment_targets.h) on a tiny rendered fragment (3 views at
// 64x48, 24³ at 16 cm, seed 5), every finest voxel of the grid as the finest level:
//  - plane ids are compact (0..Ngt−1, each with >= min_plane_voxels voxels, scene ids increasing), and a
//    voxel labelled k lies within max_distance_voxels of scene plane k and is GT-occupied;
//  - the normal is the unit scene normal, n·x + d = −0.12·o, and x + c is the plane's voxel centroid;
//  - an independent check through the renderer: a pixel's back-projected hit point's nearest voxel, when
//    labelled, carries the pixel's rendered plane id for >= 90 % of such pixels (corners and the band
//    where two planes meet may disagree);
//  - per level, the occupancy target counts as many ones as the ground truth has voxels;
//  - bad options and missing ground truth are refused.
#include <gtest/gtest.h>

#include <Eigen/LU>

#include <cmath>
#include <set>

#include "engine/util/error.h"
#include "host/pipeline/synth_fragment.h"
#include "host/synth/scene_generator.h"
#include "host/training/fragment_targets.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace tr = host::training;

class FragmentTargets : public test::VkTest {};

pipeline::SynthFragmentOptions tiny_options() {
  pipeline::SynthFragmentOptions so = pipeline::SynthFragmentOptions::tiny();
  so.scene_seed = 5;  // a fragment with three planes in its volume (seed 3 shows the floor only)
  return so;
}

tr::LevelVoxels dense(const ops::FragmentGrid& g, int stride) {
  tr::LevelVoxels l;
  l.stride = stride;
  for (int32_t z = 0; z < g.dims[2]; z += stride)
    for (int32_t y = 0; y < g.dims[1]; y += stride)
      for (int32_t x = 0; x < g.dims[0]; x += stride) l.coords.push_back({x, y, z});
  return l;
}

Eigen::Vector3d position(const ops::FragmentGrid& g, const std::array<int32_t, 3>& c) {
  return {g.origin[0] + c[0] * g.voxel_size, g.origin[1] + c[1] * g.voxel_size,
          g.origin[2] + c[2] * g.voxel_size};
}

TEST_F(FragmentTargets, ExactPlanesOfASynthFragment) {
  const pipeline::SynthFragmentOptions so = tiny_options();
  const pipeline::SynthFragment f = pipeline::synth_fragment(ctx(), so);
  const host::synth::SynthScene scene = host::synth::generate_scene(so.scene_seed);
  const ops::FragmentGrid& g = f.inputs.grid;
  const std::vector<tr::LevelVoxels> levels = {dense(g, 4), dense(g, 2), dense(g, 1)};
  const tr::FragmentTargetOptions o;
  const tr::FragmentTargets t = tr::fragment_targets(scene, g, levels.back(), levels, f.inputs.occupancy, o);

  const tr::LevelVoxels& fine = levels.back();
  ASSERT_EQ(t.plane.size(), fine.coords.size());
  ASSERT_GE(t.num_planes, 3) << "a room fragment shows at least three planes";
  ASSERT_EQ(t.scene_plane.size(), size_t(t.num_planes));
  for (size_t k = 1; k < t.scene_plane.size(); ++k) EXPECT_LT(t.scene_plane[k - 1], t.scene_plane[k]);

  std::vector<int64_t> count(size_t(t.num_planes), 0);
  std::vector<Eigen::Vector3d> centroid(size_t(t.num_planes), Eigen::Vector3d::Zero());
  std::set<std::array<int32_t, 3>> occupied(f.inputs.occupancy.back().coords.begin(),
                                            f.inputs.occupancy.back().coords.end());
  ASSERT_EQ(f.inputs.occupancy.back().stride, 1);
  int64_t labelled = 0;
  for (size_t v = 0; v < t.plane.size(); ++v) {
    const int k = t.plane[v];
    ASSERT_GE(k, -1);
    ASSERT_LT(k, t.num_planes);
    if (k < 0) continue;
    ++labelled;
    ++count[size_t(k)];
    const Eigen::Vector3d x = position(g, fine.coords[v]);
    centroid[size_t(k)] += x;
    const host::synth::SynthPlane& p = scene.planes[size_t(t.scene_plane[size_t(k)])];
    const double distance = p.normal.dot(x) + p.offset;
    EXPECT_LE(std::abs(distance), o.max_distance_voxels * g.voxel_size + 1e-9);
    EXPECT_TRUE(occupied.count(fine.coords[v])) << "a labelled voxel must be GT-occupied";
    const Eigen::Vector3f n(t.normal[3 * v], t.normal[3 * v + 1], t.normal[3 * v + 2]);
    EXPECT_NEAR(n.norm(), 1.0f, 1e-6f);
    EXPECT_NEAR((n.cast<double>() - p.normal).norm(), 0.0, 1e-6);
    EXPECT_NEAR(distance, -0.12 * t.offset[v], 1e-5);
  }
  for (int k = 0; k < t.num_planes; ++k) {
    EXPECT_GE(count[size_t(k)], o.min_plane_voxels) << "plane " << k;
    centroid[size_t(k)] /= double(count[size_t(k)]);
    EXPECT_NEAR((centroid[size_t(k)] - t.plane_centre[size_t(k)]).norm(), 0.0, 1e-9);
  }
  for (size_t v = 0; v < t.plane.size(); ++v) {
    if (t.plane[v] < 0) continue;
    const Eigen::Vector3d vote = position(g, fine.coords[v]) +
                                 Eigen::Vector3d(t.center[3 * v], t.center[3 * v + 1], t.center[3 * v + 2]);
    EXPECT_NEAR((vote - t.plane_centre[size_t(t.plane[v])]).norm(), 0.0, 1e-5);
  }
  EXPECT_GT(double(labelled), 0.3 * double(occupied.size())) << "most of the band lies on planes";

  // The renderer's plane ids agree with the labels at the hit points' nearest voxels.
  int64_t compared = 0, agree = 0;
  for (size_t view = 0; view < f.frames.size(); ++view) {
    const auto& r = f.frames[view];
    const host::CameraView& cam = f.inputs.views[view];
    const Eigen::Matrix3d Kinv = cam.K.inverse();
    for (int py = 0; py < r.height; ++py)
      for (int px = 0; px < r.width; ++px) {
        const size_t i = size_t(py) * size_t(r.width) + size_t(px);
        if (r.depth[i] <= 0 || r.ids[i] < 0) continue;
        const Eigen::Vector3d pc = double(r.depth[i]) * (Kinv * Eigen::Vector3d(px + 0.5, py + 0.5, 1.0));
        const Eigen::Vector3d pw = cam.pose.topLeftCorner<3, 3>() * pc + cam.pose.topRightCorner<3, 1>();
        std::array<int32_t, 3> c{};
        bool inside = true;
        for (int a = 0; a < 3; ++a) {
          c[size_t(a)] = int32_t(std::lround((pw[a] - g.origin[size_t(a)]) / g.voxel_size));
          inside = inside && c[size_t(a)] >= 0 && c[size_t(a)] < g.dims[size_t(a)];
        }
        if (!inside) continue;
        const size_t v = (size_t(c[2]) * size_t(g.dims[1]) + size_t(c[1])) * size_t(g.dims[0]) + size_t(c[0]);
        if (t.plane[v] < 0) continue;
        ++compared;
        agree += t.scene_plane[size_t(t.plane[v])] == r.ids[i] ? 1 : 0;
      }
  }
  ASSERT_GT(compared, 500);
  EXPECT_GE(double(agree), 0.9 * double(compared)) << agree << " of " << compared;

  ASSERT_EQ(t.occupancy.size(), levels.size());
  for (size_t l = 0; l < levels.size(); ++l) {
    double ones = 0;
    for (float x : t.occupancy[l]) {
      EXPECT_TRUE(x == 0.0f || x == 1.0f);
      ones += x;
    }
    EXPECT_EQ(ones, double(f.inputs.occupancy[l].coords.size())) << "level " << l;
  }
}

TEST_F(FragmentTargets, RefusesBadOptionsAndMissingTruth) {
  const host::synth::SynthScene scene = host::synth::generate_scene(3);
  ops::FragmentGrid g;
  g.dims = {8, 8, 8};
  g.voxel_size = 0.16;
  const tr::LevelVoxels fine = dense(g, 1);
  tr::FragmentTargetOptions o;
  o.require_occupied = true;
  EXPECT_THROW(tr::fragment_targets(scene, g, fine, {}, {}, o), Error);  // no stride-1 truth
  o.require_occupied = false;
  EXPECT_THROW(tr::fragment_targets(scene, g, fine, {dense(g, 2)}, {}, o), Error);  // no stride-2 truth
  EXPECT_THROW(tr::fragment_targets(scene, g, dense(g, 2), {}, {}, o), Error);      // finest stride 2
  o.max_distance_voxels = 0;
  EXPECT_THROW(tr::fragment_targets(scene, g, fine, {}, {}, o), Error);
  o.max_distance_voxels = 1;
  o.min_plane_voxels = 0;
  EXPECT_THROW(tr::fragment_targets(scene, g, fine, {}, {}, o), Error);
}

}  // namespace
}  // namespace uniplane
