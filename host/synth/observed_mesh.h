// The part of a plane set's meshes that a posed depth video observes: the synthetic counterpart of a
// scanned GT mesh (ScanNet's meshes, from which PlanarRecon's plane GT is made, only hold surfaces some
// frame's depth saw), so that recall and completion are measured against what the video shows.
#pragma once

#include <Eigen/Core>

#include <cstdint>
#include <span>
#include <vector>

#include "host/planes/plane_set.h"

namespace uniplane::host::synth {

struct ObservationOptions {
  // A vertex at camera depth z is seen when some pixel of the 3x3 block around its projection holds a
  // depth within abs_tolerance_m + rel_tolerance · z of z (the block absorbs rounding at grazing angles
  // and the one-pixel jitter of edges; an occluder in front leaves every pixel of the block short).
  double abs_tolerance_m = 0.03, rel_tolerance = 0.02;
  double near_m = 0.05;  // vertices closer to the camera than this are not seen
};

// Accumulates, over frames, which mesh vertices of `set` (every plane's `vertices`, in order) some frame
// sees. The set must outlive the tracker and stay unchanged.
class ObservedVertices {
 public:
  explicit ObservedVertices(const PlaneSet& set, ObservationOptions options = {});

  // One frame: cam_to_world row-major [R | t] (OpenCV camera axes), K its pinhole intrinsics, depth its
  // width x height camera z-depths in metres (row-major, 0 = no hit).
  void observe(const Eigen::Matrix4d& cam_to_world, const Eigen::Matrix3d& K, int width, int height,
               std::span<const float> depth);

  // Per plane, the triangles whose three vertices were seen, with unused vertices dropped (ids, normals,
  // colours, polygons and frames kept); planes with no seen triangle are left out.
  PlaneSet observed_part() const;
  // Seen vertices / all vertices.
  double observed_fraction() const;

 private:
  const PlaneSet& set_;
  ObservationOptions options_;
  std::vector<std::vector<uint8_t>> seen_;  // per plane, per vertex
};

}  // namespace uniplane::host::synth
