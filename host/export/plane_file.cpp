#include "host/export/plane_file.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include "engine/util/error.h"
#include "host/export/glb_writer.h"
#include "host/export/planes_json.h"
#include "host/export/ply_writer.h"

namespace uniplane::host {

namespace {

std::string lower_extension(const std::string& path) {
  std::string e = std::filesystem::path(path).extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e;
}

}  // namespace

bool is_plane_file_path(const std::string& path) {
  const std::string e = lower_extension(path);
  return e == ".glb" || e == ".ply" || e == ".json";
}

void write_plane_file(const std::string& path, const PlaneSet& set) {
  namespace fs = std::filesystem;
  const std::string e = lower_extension(path);
  if (!is_plane_file_path(path)) throw Error(path + ": a plane file must end in .glb, .ply or .json");
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    fs::create_directories(parent, ec);
    if (!fs::is_directory(parent))
      throw Error(path + ": cannot create the folder " + parent.string() + " (" + ec.message() + ")");
  }
  if (e == ".glb")
    write_glb(path, set);
  else if (e == ".ply")
    write_planarrecon_ply(path, set);
  else
    write_planes_json(path, set);
}

}  // namespace uniplane::host
