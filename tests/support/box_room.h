// An analytic test scene: the inside of an axis-aligned box room [0, size] (walls, floor, ceiling) with
// optional solid axis-aligned boxes standing in it, rendered to exact depth maps by ray casting, and its
// true surface as a distance function and a list of planar rectangles.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "engine/ops/tsdf.h"

namespace uniplane::test {

struct SolidBox {
  Eigen::Vector3d lo, hi;
};

struct BoxRoom {
  Eigen::Vector3d size{3, 2.5, 2};
  std::vector<SolidBox> solids;
};

// A planar rectangle of the scene's surface: points x with n·x + d = 0 inside [lo, hi] (a degenerate box
// along the normal axis). n points into free space.
struct SceneRect {
  Eigen::Vector3d normal;
  double offset;
  Eigen::Vector3d lo, hi;
  double area() const;
};

// Camera-to-world pose at `eye` looking at `target`, OpenCV axes, world z as up.
Eigen::Matrix4d look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target);

// Depth (z along the camera axis, metres) of every pixel; 0 where the ray hits nothing (cannot happen
// from inside the room).
std::vector<float> render_depth(const BoxRoom& room, const Eigen::Matrix3d& K, const Eigen::Matrix4d& c2w,
                                int width, int height);

// Index into scene_rects(room) of the face each pixel's ray hits first, -1 where it hits none of them
// (the floor under a box cannot be hit; a face against a wall is the wall's).
std::vector<int> render_face_ids(const BoxRoom& room, const Eigen::Matrix3d& K, const Eigen::Matrix4d& c2w,
                                 int width, int height);

// Distance from p to the nearest surface point of the scene (walls and solid boxes).
double distance_to_surface(const BoxRoom& room, const Eigen::Vector3d& p);

// The visible planar faces: 6 walls, and the 5 faces of each solid (its bottom stands on the floor only
// when lo.z == 0, then it is left out; a face touching a wall is left out too).
std::vector<SceneRect> scene_rects(const BoxRoom& room);

ops::TsdfView tsdf_view(const Eigen::Matrix3d& K, const Eigen::Matrix4d& c2w);

}  // namespace uniplane::test
