// The synthetic scene generator and writer: the room / furniture / camera rules over many seeds
// (CPU only), and a small rendered scene written to disk that must be self-consistent: read back by the
// ScanNet reader, depth of frame i reprojected into frame j agrees where the same plane is visible, every
// pixel with plane id k back-projects onto plane k within 1 mm, every listed plane is seen, and the same
// seed gives the same bytes.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "host/export/planes_json.h"
#include "host/export/ply_mesh.h"
#include "host/export/ply_reader.h"
#include "host/fragments/fragments.h"
#include "host/io/scene_reader.h"
#include "host/synth/camera_path.h"
#include "host/synth/contact_sheet.h"
#include "host/synth/scene_generator.h"
#include "host/synth/scene_writer.h"
#include "host/synth/textures.h"
#include "tests/support/scene_fixtures.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using namespace host::synth;

constexpr int kSeeds = 40;

bool axis_aligned(const Eigen::Vector3d& n) {
  return n.cwiseAbs().maxCoeff() > 1 - 1e-9;
}

TEST(SynthGenerator, RoomsFurnitureAndPlaneCountsFollowTheRules) {
  std::set<std::string> shapes, families;
  int slanted_scenes = 0, rotated_scenes = 0, door_scenes = 0, window_scenes = 0, small_planes = 0;
  for (uint64_t seed = 0; seed < kSeeds; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    SceneOptions small_textures;
    small_textures.texture_size = 32;  // the rules do not depend on texture resolution
    const SynthScene s = generate_scene(seed, small_textures);
    shapes.insert(s.room_shape);
    const Eigen::Vector2d extent = s.footprint_max() - s.footprint_min();
    EXPECT_GE(extent.minCoeff(), 3.0);
    EXPECT_LE(extent.maxCoeff(), 8.0);
    EXPECT_GE(s.height, 2.4);
    EXPECT_LE(s.height, 3.2);
    EXPECT_GE(s.planes.size(), 10u);
    EXPECT_LE(s.planes.size(), 40u);
    std::map<PlaneKind, int> kinds;
    bool slanted = false, rotated = false;
    for (const auto& p : s.planes) {
      ++kinds[p.kind];
      EXPECT_NEAR(p.normal.norm(), 1.0, 1e-12);
      EXPECT_GT(p.area(), 0.0) << p.label;
      if (p.area() < 0.1) ++small_planes;
      // Every piece vertex lies on its plane.
      for (const auto& piece : p.world_pieces())
        for (const auto& v : piece) EXPECT_LT(std::abs(p.normal.dot(v) + p.offset), 1e-9) << p.label;
      const double nz = std::abs(p.normal.z());
      if (nz > 1e-6 && nz < 1 - 1e-6) slanted = true;
      if (!axis_aligned(p.normal) && nz < 1e-6 && p.kind == PlaneKind::furniture) rotated = true;
      families.insert(texture_family_name(s.textures[size_t(p.texture)].family));
    }
    bool door = false, window = false;
    for (const auto& p : s.planes)
      door |= p.label.rfind("door", 0) == 0, window |= p.label.rfind("window", 0) == 0;
    door_scenes += door;
    window_scenes += window;
    slanted_scenes += slanted;
    rotated_scenes += rotated;
    EXPECT_EQ(kinds[PlaneKind::floor], 1);
    EXPECT_EQ(kinds[PlaneKind::ceiling], 1);
    EXPECT_GE(kinds[PlaneKind::wall], 4);
    EXPECT_GE(s.lights.size(), 1u);
  }
  EXPECT_EQ(shapes, (std::set<std::string>{"L-shaped", "rectangular"}));
  EXPECT_GE(door_scenes, kSeeds * 3 / 4);  // a door unless no wall had room
  EXPECT_GE(window_scenes, kSeeds / 2);
  EXPECT_GE(slanted_scenes, kSeeds / 3);
  EXPECT_GE(rotated_scenes, kSeeds / 5);
  EXPECT_GT(small_planes, kSeeds);  // jambs, lintels, sills, pedestals: small planes are common
  for (const char* f : {"noise", "tiles", "stripes", "wood", "plaster"}) EXPECT_TRUE(families.count(f)) << f;
}

TEST(SynthGenerator, SameSeedSameSceneOtherSeedOtherScene) {
  const SynthScene a = generate_scene(7), b = generate_scene(7), c = generate_scene(8);
  ASSERT_EQ(a.planes.size(), b.planes.size());
  for (size_t i = 0; i < a.planes.size(); ++i) {
    EXPECT_EQ(a.planes[i].normal, b.planes[i].normal);
    EXPECT_EQ(a.planes[i].offset, b.planes[i].offset);
    EXPECT_EQ(a.planes[i].pieces, b.planes[i].pieces);
  }
  ASSERT_EQ(a.textures.size(), b.textures.size());
  for (size_t i = 0; i < a.textures.size(); ++i) EXPECT_EQ(a.textures[i].rgba, b.textures[i].rgba);
  EXPECT_NE(a.footprint, c.footprint);
}

// Photographs (where Debian packages ship them; here a PNG the test writes) become mirrored, linear
// textures, and scenes given photos use some.
TEST(SynthTextures, PhotographsAreFoundScaledLinearisedAndUsed) {
  test::TempDir dir("photos");
  cv::Mat img(60, 120, CV_8UC3, cv::Scalar(10, 128, 250));  // BGR
  ASSERT_TRUE(cv::imwrite(dir.str("wall.png"), img));
  test::write_text(dir.path() / "notes.txt", "not a picture");
  const auto photos = find_photos({dir.str(), dir.str("missing")});
  ASSERT_EQ(photos, std::vector<std::string>{dir.str("wall.png")});
  const auto tex = photo_texture(photos[0], 1.5, 64);
  ASSERT_TRUE(tex.has_value());
  EXPECT_EQ(tex->family, TextureFamily::photo);
  EXPECT_EQ(tex->width, 64);
  EXPECT_EQ(tex->height, 32);
  EXPECT_TRUE(tex->mirror);
  EXPECT_NEAR(tex->metres_per_repeat.x(), 1.5, 1e-12);
  EXPECT_NEAR(tex->metres_per_repeat.y(), 0.75, 1e-12);
  // sRGB 250 (red) -> linear 0.955, capped at 0.9 albedo; 128 -> 0.216; 10 -> 0.003.
  EXPECT_EQ(tex->rgba[0], uint8_t(std::lround(0.9 * 255)));
  EXPECT_NEAR(tex->rgba[1], 0.2158 * 255, 1.0);
  EXPECT_NEAR(tex->rgba[2], 0.0030 * 255, 1.0);
  EXPECT_FALSE(photo_texture(dir.str("notes.txt"), 1.0).has_value());
  int photo_textures = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    SceneOptions o;
    o.photos = photos;
    o.texture_size = 16;
    for (const auto& t : generate_scene(seed, o).textures) photo_textures += t.family == TextureFamily::photo;
  }
  EXPECT_GT(photo_textures, 0);
}

TEST(SynthCamera, HandHeldPathStaysInsideAtWalkingSpeed) {
  for (uint64_t seed = 0; seed < 12; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    SceneOptions small_textures;
    small_textures.texture_size = 16;
    const SynthScene s = generate_scene(seed, small_textures);
    const CameraPathOptions o;
    const auto poses = camera_path(s, 300, seed, o);
    ASSERT_EQ(poses.size(), 300u);
    double yaw_min = 1e9, yaw_max = -1e9;
    for (size_t i = 0; i < poses.size(); ++i) {
      const Eigen::Vector3d c = poses[i].block<3, 1>(0, 3);
      EXPECT_GE(c.z(), 1.2);
      EXPECT_LE(c.z(), 1.8);
      EXPECT_TRUE(s.is_free(c.head<2>(), o.wall_margin, o.clearance)) << c.transpose();
      const Eigen::Matrix3d R = poses[i].topLeftCorner<3, 3>();
      EXPECT_LT((R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff(), 1e-12);
      EXPECT_GT(R.determinant(), 0);
      // Roll stays small: the camera x axis is nearly horizontal; pitch within ±45°.
      EXPECT_LT(std::abs(R(2, 0)), std::sin(10 * std::numbers::pi / 180));
      EXPECT_LT(std::abs(R(2, 2)), std::sin(45 * std::numbers::pi / 180));
      if (i) {
        const double step = (c - poses[i - 1].block<3, 1>(0, 3)).norm();
        EXPECT_LE(step, 0.5 / 30 + 1e-9);
      }
      const double yaw = std::atan2(R(1, 2), R(0, 2));
      yaw_min = std::min(yaw_min, yaw), yaw_max = std::max(yaw_max, yaw);
    }
    EXPECT_GT(yaw_max - yaw_min, 20 * std::numbers::pi / 180);  // it sweeps
  }
  const Eigen::Matrix3d K = scannet_like_K(640, 480);
  EXPECT_NEAR(K(0, 0), 577.87, 1e-9);
  EXPECT_NEAR(K(0, 2), 319.5, 1e-9);
}

// ------------------------------------------------------------------------------- a written scene

class WrittenScene : public test::VkTest {
 protected:
  static SynthWriteOptions tiny(int frames, int width, int height) {
    SynthWriteOptions o;
    o.frames = frames;
    o.width = width;
    o.height = height;
    o.render.color_samples = 1;
    o.scene.texture_size = 64;
    return o;
  }
};

std::vector<uint8_t> file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST_F(WrittenScene, IsSelfConsistent) {
  test::TempDir tmp("synth");
  const std::string dir = tmp.str("scene");
  const auto o = tiny(30, 96, 72);
  const auto result = write_synth_scene(ctx(), dir, 5, o);
  EXPECT_EQ(result.frames, 30);
  EXPECT_FALSE(fs::exists(dir + ".partial"));
  for (const char* f : {"planes.json", "planes_mesh.ply", "intrinsic/intrinsic_color.txt", "color/29.jpg",
                        "depth/29.png", "pose/29.txt", "plane_id/29.png"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(dir) / f)) << f;

  // The ScanNet reader takes it as is (z-up world, K from intrinsic_color.txt).
  const host::Scene scene = host::read_scene(dir);
  EXPECT_EQ(scene.layout, host::SceneLayout::scannet);
  ASSERT_EQ(scene.size(), 30u);
  EXPECT_EQ(scene.width, 96);
  const host::PlaneSet planes = host::read_planes_json(dir + "/planes.json");
  EXPECT_EQ(int(planes.planes.size()), result.planes_listed);
  std::map<int, const host::Plane*> by_id;
  for (const auto& p : planes.planes) by_id[p.id] = &p;

  const int W = scene.width, H = scene.height;
  std::vector<cv::Mat> depth(scene.size()), ids(scene.size());
  for (size_t i = 0; i < scene.size(); ++i) {
    depth[i] = scene.load_depth(i);
    ids[i] = cv::imread(dir + "/plane_id/" + std::to_string(i) + ".png", cv::IMREAD_ANYDEPTH);
    ASSERT_EQ(ids[i].type(), CV_16UC1);
  }
  auto ray = [&](size_t i, double u, double v) {
    const Eigen::Matrix3d& K = scene.frames[i].K;
    return Eigen::Vector3d((u - K(0, 2)) / K(0, 0), (v - K(1, 2)) / K(1, 1), 1.0);
  };

  // Every pixel with plane id k back-projects onto plane k within 1 mm (depth is stored in whole mm).
  std::set<int> seen;
  double worst = 0;
  size_t labelled = 0;
  for (size_t i = 0; i < scene.size(); ++i)
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x) {
        const int id = int(ids[i].at<uint16_t>(y, x)) - 1;
        const float d = depth[i].at<float>(y, x);
        if (id < 0) {
          EXPECT_EQ(d, 0.f);
          continue;
        }
        ASSERT_TRUE(by_id.count(id)) << "frame " << i << " shows plane " << id
                                     << ", which planes.json does not list";
        seen.insert(id);
        ++labelled;
        const Eigen::Matrix4d& T = scene.frames[i].pose;
        const Eigen::Vector3d X = T.topLeftCorner<3, 3>() * (ray(i, x, y) * d) + T.topRightCorner<3, 1>();
        worst = std::max(worst, std::abs(by_id[id]->normal.dot(X) + by_id[id]->offset));
      }
  EXPECT_LT(worst, 1e-3);
  EXPECT_GT(labelled, size_t(W * H) * scene.size() * 9 / 10);  // a closed room: nearly every pixel hits
  // Each listed plane is visible in at least one frame.
  EXPECT_EQ(seen.size(), by_id.size());

  // Depth of frame i reprojected into frame j agrees where the same plane is visible there: 1/z is
  // affine in the pixel on a plane, so bilinear interpolation of inverse depth between four pixels of
  // that plane is exact but for the mm rounding.
  size_t compared = 0, disagree = 0;
  for (size_t i = 0; i < scene.size(); i += 3) {
    const size_t j = (i + 11) % scene.size();
    const Eigen::Matrix4d j_from_i = scene.frames[j].pose.inverse() * scene.frames[i].pose;
    for (int y = 0; y < H; y += 2)
      for (int x = 0; x < W; x += 2) {
        const int id = int(ids[i].at<uint16_t>(y, x)) - 1;
        if (id < 0) continue;
        const Eigen::Vector3d Xj =
            j_from_i.topLeftCorner<3, 3>() * (ray(i, x, y) * depth[i].at<float>(y, x)) +
            j_from_i.topRightCorner<3, 1>();
        if (Xj.z() <= 0.05) continue;
        const Eigen::Matrix3d& K = scene.frames[j].K;
        const double u = K(0, 0) * Xj.x() / Xj.z() + K(0, 2), v = K(1, 1) * Xj.y() / Xj.z() + K(1, 2);
        const int u0 = int(std::floor(u)), v0 = int(std::floor(v));
        if (u0 < 0 || v0 < 0 || u0 + 1 >= W || v0 + 1 >= H) continue;
        bool same = true;
        for (int dv = 0; dv < 2; ++dv)
          for (int du = 0; du < 2; ++du) same &= int(ids[j].at<uint16_t>(v0 + dv, u0 + du)) - 1 == id;
        if (!same) continue;  // occluded or at an edge in frame j
        const double fu = u - u0, fv = v - v0;
        auto inv = [&](int du, int dv) { return 1.0 / depth[j].at<float>(v0 + dv, u0 + du); };
        const double inv_z =
            (1 - fv) * ((1 - fu) * inv(0, 0) + fu * inv(1, 0)) + fv * ((1 - fu) * inv(0, 1) + fu * inv(1, 1));
        ++compared;
        if (std::abs(1.0 / inv_z - Xj.z()) > 2e-3) ++disagree;
      }
  }
  std::cout << "back-projection: worst plane distance " << worst * 1e3 << " mm over " << labelled
            << " pixels; reprojection: " << compared << " compared, " << disagree << " disagree; "
            << seen.size() << " planes seen\n";
  EXPECT_GT(compared, 2000u);
  EXPECT_EQ(disagree, 0u) << "of " << compared;

  // planes.json names each plane's kind and the frames that show it; the PLY's vertex colours encode
  // exactly the listed ids as (id+1)*100.
  std::ifstream json_in(dir + "/planes.json");
  const auto j = nlohmann::json::parse(json_in);
  for (const auto& jp : j["planes"]) {
    const std::string kind = jp["kind"];
    EXPECT_TRUE(kind == "floor" || kind == "wall" || kind == "ceiling" || kind == "furniture" ||
                kind == "other");
    EXPECT_FALSE(jp["frames"].empty());
  }
  const auto mesh = host::read_ply(dir + "/planes_mesh.ply");
  const auto vertex_ids = host::vertex_plane_ids(mesh, dir + "/planes_mesh.ply");
  EXPECT_EQ(std::set<int>(vertex_ids.begin(), vertex_ids.end()), seen);
  EXPECT_EQ(mesh.colors.at(0), host::encode_plane_color(vertex_ids.at(0)));
  // Dense like a scanned mesh: no triangle edge over 5 cm; and like a scan, the triangles cover only what
  // the frames' depth observed of the seen planes: part of their area, not all of it (the short path sees
  // only some of every wall).
  double longest = 0, mesh_area = 0;
  for (const auto& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[size_t(f[0])], b = mesh.vertices[size_t(f[1])],
                          c = mesh.vertices[size_t(f[2])];
    longest = std::max({longest, (b - a).norm(), (c - b).norm(), (a - c).norm()});
    mesh_area += 0.5 * (b - a).cross(c - a).norm();
  }
  const SynthScene generated = generate_scene(5, o.scene);  // the same scene again
  double plane_area = 0;
  for (int id : seen) plane_area += generated.planes[size_t(id)].area();
  EXPECT_LE(longest, 0.05 + 1e-6);
  EXPECT_LT(mesh_area, 0.95 * plane_area);
  EXPECT_GT(mesh_area, 0.1 * plane_area);

  // `uniplane info` reads it.
  const auto plan = host::plan_fragments(host::camera_views(scene), host::FragmentConfig{});
  EXPECT_GE(plan.keyframes.size(), 1u);
}

TEST_F(WrittenScene, SameSeedSameBytes) {
  test::TempDir tmp("synth_bytes");
  const auto o = tiny(3, 40, 30);
  write_synth_scene(ctx(), tmp.str("a"), 11, o);
  write_synth_scene(ctx(), tmp.str("b"), 11, o);
  write_synth_scene(ctx(), tmp.str("c"), 12, o);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(tmp.path() / "a")) {
    if (!e.is_regular_file()) continue;
    const fs::path rel = fs::relative(e.path(), tmp.path() / "a");
    EXPECT_EQ(file_bytes(e.path()), file_bytes(tmp.path() / "b" / rel)) << rel;
    ++files;
  }
  EXPECT_EQ(files, 3u * 4 + 4);  // color, depth, pose, plane_id per frame; 2 intrinsics, json, ply
  EXPECT_NE(file_bytes(tmp.path() / "a" / "planes.json"), file_bytes(tmp.path() / "c" / "planes.json"));
  // The contact sheet: a row each of RGB, depth and plane ids for 3 frames; errors name the folder.
  const cv::Mat sheet = make_contact_sheet(tmp.str("a"), 3, 40);
  EXPECT_EQ(sheet.type(), CV_8UC3);
  EXPECT_EQ(sheet.cols, 3 * 40);
  EXPECT_EQ(sheet.rows, 3 * 30);
  write_contact_sheet(tmp.str("a"), tmp.str("sheet.png"), 2, 40);
  EXPECT_EQ(cv::imread(tmp.str("sheet.png")).cols, 2 * 40);
  try {
    make_contact_sheet(tmp.str("nope"));
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(tmp.str("nope")), std::string::npos) << e.what();
  }
  // An existing scene is not overwritten unless asked.
  EXPECT_THROW(write_synth_scene(ctx(), tmp.str("a"), 11, o), Error);
}

}  // namespace
}  // namespace uniplane
