// A scan of the box room (tests/support/box_room.h) as the GT tests need it: a small room with one box,
// camera views that see every face, the scan written as a 7-Scenes RGB-D folder (16-bit millimetre
// depth PNGs, colour PNGs, pose files, camera-intrinsics.txt), and the room's true surface as a dense
// plane mesh with one id per planar face.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "host/export/ply_mesh.h"
#include "tests/support/box_room.h"

namespace uniplane::test {

// 1.6 x 1.3 x 1.1 m with one 0.4 x 0.35 x 0.37 m box standing on the floor in the middle.
BoxRoom small_box_room();

// Views from eight eyes around the box towards every wall, the floor, the ceiling, the box and the room's
// corners (an unseen box face would leave TSDF's "shadow" surface behind the box).
std::vector<Eigen::Matrix4d> box_room_views(const BoxRoom& room);

struct ScanCamera {
  int width = 241, height = 181;
  Eigen::Matrix3d K = (Eigen::Matrix3d() << 165, 0, 120.3, 0, 165, 90.1, 0, 0, 1).finished();
};

// The colour of face r of scene_rects (RGB; distinct, mid-range so averages are not clipped).
std::array<uint8_t, 3> box_room_face_color(int r);

// frame-%06d.{color.png, depth.png, pose.txt} and camera-intrinsics.txt under `dir` (created); each face
// is painted in box_room_face_color.
void write_seven_scenes_scan(const std::string& dir, const BoxRoom& room,
                             const std::vector<Eigen::Matrix4d>& views, const ScanCamera& camera = {});

// The visible planar faces (scene_rects minus the floor under the boxes) as grids of `spacing` metres,
// vertex labels = the rect's index in scene_rects, colours = PlanarRecon's id encoding.
host::PlyMesh box_room_plane_mesh(const BoxRoom& room, double spacing = 0.02);

}  // namespace uniplane::test
