#include "host/export/planes_json.h"

#include <fstream>
#include <iterator>
#include <limits>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"
#include "host/planes/polygon_triangulation.h"
#include "host/util/atomic_file.h"

namespace uniplane::host {

namespace {

nlohmann::json vec3(const Eigen::Vector3d& v) {
  return nlohmann::json::array({v.x(), v.y(), v.z()});
}

Eigen::Vector3d read_vec3(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array() || j.size() != 3) throw Error(where + " must be an array of 3 numbers");
  Eigen::Vector3d v;
  for (int k = 0; k < 3; ++k) {
    if (!j[k].is_number()) throw Error(where + " must be an array of 3 numbers");
    v[k] = j[k].get<double>();
  }
  return v;
}

double read_number(const nlohmann::json& j, const std::string& where) {
  if (!j.is_number()) throw Error(where + " must be a number");
  return j.get<double>();
}

// An integer in [lo, hi]; a float, a bool or a value outside the range throws (no silent narrowing).
int64_t read_integer(const nlohmann::json& j, const std::string& where, int64_t lo, int64_t hi) {
  const bool in_range =
      (j.is_number_unsigned() && j.get<uint64_t>() <= uint64_t(hi)) ||
      (j.is_number_integer() && !j.is_number_unsigned() && j.get<int64_t>() >= lo && j.get<int64_t>() <= hi);
  if (!in_range)
    throw Error(where + " must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                "], got " + (j.is_number() ? j.dump() : std::string(j.type_name())));
  return j.get<int64_t>();
}

std::vector<int> read_integers(const nlohmann::json& j, const std::string& where) {
  if (!j.is_array()) throw Error(where + " must be an array of integers");
  std::vector<int> out;
  for (const auto& e : j)
    out.push_back(
        int(read_integer(e, where, std::numeric_limits<int>::min(), std::numeric_limits<int>::max())));
  return out;
}

}  // namespace

nlohmann::json planes_to_json(const PlaneSet& set) {
  nlohmann::json planes = nlohmann::json::array();
  for (const auto& p : set.planes) {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
    Eigen::Vector3d hi = -lo;
    auto grow = [&](const Eigen::Vector3d& v) { lo = lo.cwiseMin(v), hi = hi.cwiseMax(v); };
    for (const auto& v : p.vertices) grow(v);
    nlohmann::json polygons = nlohmann::json::array();
    for (const auto& poly : p.polygons) {
      nlohmann::json loop = nlohmann::json::array();
      for (const auto& v : poly) loop.push_back(vec3(v)), grow(v);
      polygons.push_back(std::move(loop));
    }
    const bool empty = !(lo.x() <= hi.x());
    nlohmann::json j;
    j["id"] = p.id;
    j["normal"] = vec3(p.normal);
    j["offset"] = p.offset;
    j["area"] = p.area();
    j["centroid"] = vec3(p.centroid());
    j["bbox_min"] = empty ? nlohmann::json(nullptr) : vec3(lo);
    j["bbox_max"] = empty ? nlohmann::json(nullptr) : vec3(hi);
    j["vertex_count"] = p.vertices.size();
    j["face_count"] = p.faces.size();
    j["polygons"] = std::move(polygons);
    j["color"] = {p.color[0], p.color[1], p.color[2]};
    j["textured"] = p.texture.has_value();
    j["score"] = p.score;
    j["fragments"] = p.fragments;
    j["frames"] = p.frames;
    planes.push_back(std::move(j));
  }
  return {
      {"format", "uniplane-planes"}, {"version", 1}, {"plane_count", set.planes.size()}, {"planes", planes}};
}

void write_planes_json(const std::string& path, const PlaneSet& set) {
  validate_plane_set(set, path);
  write_file_atomically(path, planes_to_json(set).dump(1) + "\n");
}

PlaneSet read_planes_json(const std::string& path) {
  limits::check_file_size(path, limits::kMaxJsonFileBytes, "the size of planes.json");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the file (missing or unreadable)");
  const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path + ": reading failed");
  return parse_planes_json(text, path);
}

PlaneSet parse_planes_json(std::string_view text, const std::string& path) {
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
  if (!root.is_object() || !root.contains("planes") || !root["planes"].is_array())
    throw Error(path + ": expected an object with a \"planes\" array");
  if (root["planes"].size() > limits::kMaxPlanes)
    throw limits::input_limit_error(path, "the number of planes", root["planes"].size(), limits::kMaxPlanes);
  PlaneSet set;
  for (size_t i = 0; i < root["planes"].size(); ++i) {
    const auto& j = root["planes"][i];
    const std::string where = path + ": planes[" + std::to_string(i) + "]";
    if (!j.is_object()) throw Error(where + " must be an object");
    for (const char* key : {"id", "normal", "offset"})
      if (!j.contains(key)) throw Error(where + " has no \"" + key + "\"");
    Plane p;
    p.id = int(read_integer(j["id"], where + ".id", 0, std::numeric_limits<int>::max()));
    p.normal = read_vec3(j["normal"], where + ".normal");
    p.offset = read_number(j["offset"], where + ".offset");
    if (j.contains("polygons")) {
      if (!j["polygons"].is_array()) throw Error(where + ".polygons must be an array of loops");
      size_t vertices = 0;
      for (const auto& loop : j["polygons"]) {
        if (!loop.is_array()) throw Error(where + ".polygons must be an array of loops");
        vertices += loop.size();
        if (vertices > limits::kMaxPlanePolygonVertices)
          throw limits::input_limit_error(where, "the number of polygon vertices", vertices,
                                          limits::kMaxPlanePolygonVertices);
        std::vector<Eigen::Vector3d> poly;
        for (const auto& v : loop) poly.push_back(read_vec3(v, where + ".polygons"));
        p.polygons.push_back(std::move(poly));
      }
    }
    if (j.contains("color")) {
      const auto& c = j["color"];
      if (!c.is_array() || c.size() != 3) throw Error(where + ".color must be an array of 3 integers");
      for (int k = 0; k < 3; ++k) p.color[k] = uint8_t(read_integer(c[k], where + ".color", 0, 255));
    }
    if (j.contains("score")) p.score = read_number(j["score"], where + ".score");
    if (j.contains("fragments")) p.fragments = read_integers(j["fragments"], where + ".fragments");
    if (j.contains("frames")) p.frames = read_integers(j["frames"], where + ".frames");
    set.planes.push_back(std::move(p));
  }
  validate_plane_set(set, path);
  // Every loop must triangulate, as the exporters, eval and refinement mesh it next: a loop that cannot
  // (too few corners, no area, self-intersecting) is refused here, naming the file, not later without it.
  size_t total = 0;
  for (size_t i = 0; i < set.planes.size(); ++i) {
    const Plane& p = set.planes[i];
    const auto [u, v] = plane_basis(p.normal);
    for (size_t k = 0; k < p.polygons.size(); ++k) {
      total += p.polygons[k].size();
      if (total > limits::kMaxPolygonVerticesPerFile)
        throw limits::input_limit_error(path, "the number of polygon vertices of all planes", total,
                                        limits::kMaxPolygonVerticesPerFile);
      std::vector<Eigen::Vector2d> loop;
      for (const auto& q : p.polygons[k]) loop.emplace_back(u.dot(q), v.dot(q));
      try {
        triangulate_polygon(loop);
      } catch (const Error& e) {
        throw Error(path + ": planes[" + std::to_string(i) + "].polygons[" + std::to_string(k) + "] (plane " +
                    std::to_string(p.id) + "): " + e.what());
      }
    }
  }
  return set;
}

}  // namespace uniplane::host
