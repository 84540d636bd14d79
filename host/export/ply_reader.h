// Reads triangle meshes from PLY files (ASCII and binary little-endian), such as PlanarRecon's and
// ScanNet's GT meshes and the `.ply` files uniplane writes.
#pragma once

#include <string>

#include "host/export/ply_mesh.h"

namespace uniplane::host {

// Vertex element: x, y, z (any numeric type) are required; red/green/blue (or r/g/b) and an integer
// plane_id or label property are read when present. Face element: a list property vertex_indices (or
// vertex_index); polygons with more than 3 corners are fan-split. Other elements and properties are
// skipped. Throws Error naming `path` for a missing or unreadable file, a malformed header, big-endian
// data, a truncated body, non-finite coordinates or a face index out of range.
PlyMesh read_ply(const std::string& path);
// The same for a PLY file's bytes in memory; `source` names them in errors.
PlyMesh parse_ply(const std::string& data, const std::string& source);

}  // namespace uniplane::host
