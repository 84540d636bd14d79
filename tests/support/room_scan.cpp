#include "tests/support/room_scan.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <stdexcept>

namespace uniplane::test {

BoxRoom small_box_room() {
  BoxRoom room;
  room.size = Eigen::Vector3d(1.6, 1.3, 1.1);
  room.solids.push_back({Eigen::Vector3d(0.65, 0.45, 0.0), Eigen::Vector3d(1.05, 0.8, 0.37)});
  return room;
}

std::vector<Eigen::Matrix4d> box_room_views(const BoxRoom& room) {
  const Eigen::Vector3d s = room.size;
  std::vector<Eigen::Matrix4d> views;
  const std::vector<Eigen::Vector3d> eyes{{0.25, 0.25, 0.75}, {0.25, 1.05, 0.6}, {1.35, 0.25, 0.9},
                                          {1.35, 1.05, 0.85}, {0.85, 0.15, 0.7}, {0.85, 1.15, 0.8},
                                          {0.2, 0.62, 0.5},   {1.45, 0.62, 0.55}};
  std::vector<Eigen::Vector3d> targets{{s.x(), 0.65, 0.5}, {0.0, 0.65, 0.55}, {0.8, s.y(), 0.5},
                                       {0.8, 0.0, 0.5},    {0.7, 0.65, 0.0},  {0.8, 0.6, s.z()},
                                       {0.85, 0.62, 0.2}};
  for (int c = 0; c < 8; ++c)
    targets.emplace_back(c & 1 ? s.x() : 0.0, c & 2 ? s.y() : 0.0, c & 4 ? s.z() : 0.0);
  for (const auto& e : eyes)
    for (const auto& t : targets)
      if ((t - e).norm() > 0.3) views.push_back(look_at(e, t));
  return views;
}

std::array<uint8_t, 3> box_room_face_color(int r) {
  static constexpr std::array<std::array<uint8_t, 3>, 12> kPalette{{{200, 60, 60},
                                                                    {60, 180, 70},
                                                                    {50, 90, 210},
                                                                    {220, 200, 40},
                                                                    {170, 60, 190},
                                                                    {40, 190, 200},
                                                                    {230, 130, 30},
                                                                    {120, 120, 120},
                                                                    {90, 40, 20},
                                                                    {150, 220, 130},
                                                                    {240, 160, 190},
                                                                    {30, 60, 90}}};
  return kPalette[size_t(r) % kPalette.size()];
}

void write_seven_scenes_scan(const std::string& dir, const BoxRoom& room,
                             const std::vector<Eigen::Matrix4d>& views, const ScanCamera& camera) {
  namespace fs = std::filesystem;
  fs::create_directories(dir);
  {
    std::ofstream k(fs::path(dir) / "camera-intrinsics.txt");
    k << std::setprecision(17);
    for (int r = 0; r < 3; ++r) k << camera.K(r, 0) << " " << camera.K(r, 1) << " " << camera.K(r, 2) << "\n";
  }
  for (size_t i = 0; i < views.size(); ++i) {
    char stem[64];
    std::snprintf(stem, sizeof stem, "frame-%06zu", i);
    const std::vector<float> depth = render_depth(room, camera.K, views[i], camera.width, camera.height);
    const std::vector<int> face = render_face_ids(room, camera.K, views[i], camera.width, camera.height);
    cv::Mat color(camera.height, camera.width, CV_8UC3, cv::Scalar(0, 0, 0));
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        const int f = face[size_t(y) * size_t(camera.width) + size_t(x)];
        if (f < 0) continue;
        const auto c = box_room_face_color(f);
        color.at<cv::Vec3b>(y, x) = cv::Vec3b(c[2], c[1], c[0]);  // OpenCV stores BGR
      }
    cv::Mat mm(camera.height, camera.width, CV_16UC1);
    for (int y = 0; y < camera.height; ++y)
      for (int x = 0; x < camera.width; ++x) {
        const float d = depth[size_t(y) * size_t(camera.width) + size_t(x)];
        mm.at<uint16_t>(y, x) = d > 0 ? uint16_t(std::lround(d * 1000.0)) : uint16_t(0);
      }
    const std::string base = (fs::path(dir) / stem).string();
    if (!cv::imwrite(base + ".depth.png", mm) || !cv::imwrite(base + ".color.png", color))
      throw std::runtime_error("write_seven_scenes_scan: cannot write " + base);
    std::ofstream pose(base + ".pose.txt");
    pose << std::setprecision(17);
    for (int r = 0; r < 4; ++r)
      pose << views[i](r, 0) << " " << views[i](r, 1) << " " << views[i](r, 2) << " " << views[i](r, 3)
           << "\n";
  }
}

host::PlyMesh box_room_plane_mesh(const BoxRoom& room, double spacing) {
  host::PlyMesh mesh;
  const auto rects = scene_rects(room);
  for (size_t r = 0; r < rects.size(); ++r) {
    const SceneRect& rect = rects[r];
    int axes[2], a = 0;
    for (int k = 0; k < 3; ++k)
      if (std::abs(rect.normal[k]) < 0.5) axes[a++] = k;
    const double lu = rect.hi[axes[0]] - rect.lo[axes[0]], lv = rect.hi[axes[1]] - rect.lo[axes[1]];
    const int nu = int(std::ceil(lu / spacing)) + 1, nv = int(std::ceil(lv / spacing)) + 1;
    std::vector<int> index(size_t(nu) * size_t(nv), -1);
    auto hidden = [&](const Eigen::Vector3d& p) {  // floor under a box (only walls can be covered)
      for (const auto& b : room.solids)
        if (r < 6 && ((p - b.lo).array() > 1e-9).count() + ((b.hi - p).array() > 1e-9).count() >= 5)
          return true;
      return false;
    };
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i) {
        Eigen::Vector3d p = rect.lo;
        p[axes[0]] += lu * i / (nu - 1);
        p[axes[1]] += lv * j / (nv - 1);
        if (hidden(p)) continue;
        index[size_t(j) * size_t(nu) + size_t(i)] = int(mesh.vertices.size());
        mesh.vertices.push_back(p);
        mesh.labels.push_back(int(r));
        mesh.colors.push_back(host::encode_plane_color(int(r)));
      }
    for (int j = 0; j + 1 < nv; ++j)
      for (int i = 0; i + 1 < nu; ++i) {
        const int q[4] = {
            index[size_t(j) * size_t(nu) + size_t(i)], index[size_t(j) * size_t(nu) + size_t(i) + 1],
            index[size_t(j + 1) * size_t(nu) + size_t(i) + 1], index[size_t(j + 1) * size_t(nu) + size_t(i)]};
        if (q[0] < 0 || q[1] < 0 || q[2] < 0 || q[3] < 0) continue;
        mesh.faces.emplace_back(q[0], q[1], q[2]);
        mesh.faces.emplace_back(q[0], q[2], q[3]);
      }
  }
  return mesh;
}

}  // namespace uniplane::test
