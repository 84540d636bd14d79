// One plane set written as one file, the format chosen by the extension: .glb (write_glb), .ply
// (PlanarRecon's id-coloured mesh, write_planarrecon_ply) or .json (write_planes_json). For commands
// whose output may be a single file instead of a folder.
#pragma once

#include <string>

#include "host/planes/plane_set.h"

namespace uniplane::host {

// True for a path ending in .glb, .ply or .json (any case).
bool is_plane_file_path(const std::string& path);
// Creates the parent folder if needed and writes the file atomically. Throws Error naming the path for
// another extension or a failed write.
void write_plane_file(const std::string& path, const PlaneSet& set);

}  // namespace uniplane::host
