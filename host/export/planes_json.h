// planes.json: the plane set as JSON for people and scripts (Python: json.load).
//
// {
//   "format": "uniplane-planes", "version": 1, "plane_count": N,
//   "planes": [ {
//     "id": 3, "normal": [nx, ny, nz], "offset": d,          // n·x + d = 0, |n| = 1, world metres
//     "area": m², "centroid": [x, y, z],                     // of the triangle mesh, area-weighted
//     "bbox_min": [x, y, z], "bbox_max": [x, y, z],          // over mesh and polygon vertices
//     "vertex_count": V, "face_count": F,                    // mesh statistics
//     "polygons": [ [[x, y, z], ...], ... ],                 // boundary loops, may be empty
//     "color": [r, g, b], "textured": false,
//     "score": s, "fragments": [...], "frames": [...] } ] }
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <string_view>

#include "host/planes/plane_set.h"

namespace uniplane::host {

nlohmann::json planes_to_json(const PlaneSet& set);
// Validates the set, then writes planes_to_json atomically.
void write_planes_json(const std::string& path, const PlaneSet& set);

// Reads back id, normal, offset, polygons, colour, score, fragments and frames (meshes are not stored
// in planes.json; planes get theirs from mesh_from_polygons). Throws Error naming `path` and the field.
PlaneSet read_planes_json(const std::string& path);
// The same for planes.json text in memory; `source` names it in errors.
PlaneSet parse_planes_json(std::string_view text, const std::string& source);

}  // namespace uniplane::host
