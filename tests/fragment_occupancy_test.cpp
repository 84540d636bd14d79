// Occupancy ground truth of a fragment read from disk (host/fragments/fragment_occupancy.h): the small
// box room written as a 7-Scenes scan (millimetre depth PNGs), cut into one fragment, fused per level.
// Every occupied voxel lies within the level's truncation of the room's true surface (widened for the
// axial distance of projective fusion, plus half-pixel and millimetre slack), the levels are populated, and
// nesting holds; a scene without depth is refused with its name.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "host/fragments/fragment_occupancy.h"
#include "host/io/scene_reader.h"
#include "tests/support/room_scan.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

class FragmentOccupancy : public test::VkTest {};

TEST_F(FragmentOccupancy, OccupiedVoxelsHugTheSurface) {
  test::TempDir tmp("fragment-occupancy");
  const test::BoxRoom room = test::small_box_room();
  test::write_seven_scenes_scan(tmp / "scan", room, test::box_room_views(room));
  host::SceneReadOptions ro;  // keep the room's world (as `uniplane gt --keep-world`)
  ro.up = Eigen::Vector3d::UnitZ();
  ro.use_gravity_file = false;
  ro.estimate_up = false;
  ro.floor = host::FloorMode::keep;
  const host::Scene scene = host::read_scene(tmp / "scan", ro);
  host::FragmentConfig fc;
  fc.views_per_fragment = 4;
  const auto plan = host::plan_fragments(host::camera_views(scene), fc);
  ASSERT_FALSE(plan.fragments.empty());
  const host::Fragment& frag = plan.fragments[0];
  ASSERT_EQ(frag.frames.size(), 4u);
  host::FragmentOccupancyOptions opt;
  opt.nest_finer_levels = false;  // each level its own TSDF (at the default centre samples)
  const auto levels = host::fragment_occupancy(ctx(), scene, frag, opt);
  ASSERT_EQ(levels.size(), 3u);
  const ops::FragmentGrid g = host::fragment_grid(frag);
  EXPECT_EQ(g.dims, (std::array<int32_t, 3>{96, 96, 96}));
  for (const auto& level : levels) {
    SCOPED_TRACE("stride " + std::to_string(level.stride));
    // The signed distance is depth − z along the optical axis, which shrinks a distance by cos of the
    // ray's angle to the axis (<= 1 / 1.356 at this camera's image corners).
    const test::ScanCamera cam;
    const double tan_corner = std::hypot(cam.width - cam.K(0, 2), cam.height - cam.K(1, 2)) / cam.K(0, 0);
    const double trunc = 3 * level.voxel_size * std::sqrt(1 + tan_corner * tan_corner);
    double worst = 0;
    for (const auto& c : level.coords) {
      const double centre = 0.5 * (level.stride - 1);  // the level's sample point in its cell
      const Eigen::Vector3d p(g.origin[0] + (c[0] + centre) * g.voxel_size,
                              g.origin[1] + (c[1] + centre) * g.voxel_size,
                              g.origin[2] + (c[2] + centre) * g.voxel_size);
      worst = std::max(worst, test::distance_to_surface(room, p));
    }
    EXPECT_LT(worst, trunc + 0.01);
    EXPECT_GT(level.coords.size(), size_t(2000 / (level.stride * level.stride)));
  }
  opt.nest_finer_levels = true;
  const auto nested = host::fragment_occupancy(ctx(), scene, frag, opt);
  using C = std::array<int32_t, 3>;
  const std::set<C> mid(nested[1].coords.begin(), nested[1].coords.end());
  for (const auto& c : nested[0].coords) ASSERT_EQ(mid.count({c[0] / 2 * 2, c[1] / 2 * 2, c[2] / 2 * 2}), 1u);
}

TEST_F(FragmentOccupancy, SceneWithoutDepthIsRefused) {
  host::Scene scene;
  scene.root = "/data/no-depth-scene";
  host::Fragment frag;
  try {
    host::fragment_occupancy(ctx(), scene, frag);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/data/no-depth-scene"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uniplane
