// PLY meshes (host/export/ply_reader.h), as eval, render-planes, refine and the mesh targets read them:
// the header, the body (ASCII or binary little-endian), then the per-vertex plane ids.
#include "host/export/ply_mesh.h"
#include "host/export/ply_reader.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string source = "fuzz-input.ply";
  try {
    const uniplane::host::PlyMesh mesh =
        uniplane::host::parse_ply(std::string(uniplane::fuzz::as_text(data, size)), source);
    uniplane::host::vertex_plane_ids(mesh, source);
  } catch (const uniplane::Error& e) {
    uniplane::fuzz::require_names(e, source);
  }
  return 0;
}
