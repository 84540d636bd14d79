// planes.json (host/export/planes_json.h), as eval, refine and the mesh targets read it, and the meshes
// the planes then get from their polygons (host/planes/polygon_triangulation.h).
#include "host/export/planes_json.h"
#include "host/planes/polygon_triangulation.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string source = "fuzz-input-planes.json";
  try {
    uniplane::host::PlaneSet set =
        uniplane::host::parse_planes_json(uniplane::fuzz::as_text(data, size), source);
    uniplane::host::mesh_from_polygons(set);
  } catch (const uniplane::Error& e) {
    uniplane::fuzz::require_names(e, source);
  }
  return 0;
}
