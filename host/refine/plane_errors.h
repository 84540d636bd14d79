// How far a plane set is from the truth, plane by plane (matched by id), and the perturbation the
// refinement experiments start from.
//   normal error: the angle between the normals (degrees);
//   offset error: the distance of the true plane's centroid to the predicted plane (m);
//   boundary IoU: the area IoU of the two boundaries, both projected onto the true plane (a 256 x 256
//     raster over their joint extent; a plane's loops are a union).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "host/planes/plane_set.h"

namespace uniplane::host {

struct PlaneError {
  int id = -1;
  double normal_deg = 0, offset_m = 0, boundary_iou = 0, true_area = 0;
};

struct PlaneSetErrors {
  int matched = 0;
  double normal_deg = 0, offset_m = 0, boundary_iou = 0;  // means over the matched planes
  // The same means weighted by the true planes' areas (a room's walls and floor, not its box sides).
  double boundary_iou_area_weighted = 0, normal_deg_area_weighted = 0, offset_m_area_weighted = 0;
  std::vector<PlaneError> planes;
};

// Planes of `gt` without a polygon or a counterpart in `pred` are skipped.
PlaneSetErrors plane_set_errors(const PlaneSet& pred, const PlaneSet& gt);

struct PlanePerturbation {
  double normal_deg = 5;   // each normal tilted by this angle about a random in-plane axis
  double offset_m = 0.05;  // each plane moved by ± this along its normal
  double shrink = 0.2;     // each boundary scaled about its centroid by 1 - shrink
  uint64_t seed = 1;
};

// Polygons are tilted, moved and shrunk about their vertex mean; meshes are rebuilt from them.
PlaneSet perturb_planes(const PlaneSet& set, const PlanePerturbation& p);

}  // namespace uniplane::host
