#include "host/export/planes_json.h"

#include <fstream>
#include <limits>

#include "engine/util/error.h"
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
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open the file (missing or unreadable)");
  nlohmann::json root;
  try {
    root = nlohmann::json::parse(in);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
  if (!root.is_object() || !root.contains("planes") || !root["planes"].is_array())
    throw Error(path + ": expected an object with a \"planes\" array");
  PlaneSet set;
  for (size_t i = 0; i < root["planes"].size(); ++i) {
    const auto& j = root["planes"][i];
    const std::string where = path + ": planes[" + std::to_string(i) + "]";
    try {
      Plane p;
      p.id = j.at("id").get<int>();
      p.normal = read_vec3(j.at("normal"), where + ".normal");
      p.offset = j.at("offset").get<double>();
      if (j.contains("polygons"))
        for (const auto& loop : j["polygons"]) {
          std::vector<Eigen::Vector3d> poly;
          for (const auto& v : loop) poly.push_back(read_vec3(v, where + ".polygons"));
          p.polygons.push_back(std::move(poly));
        }
      if (j.contains("color"))
        for (int k = 0; k < 3; ++k) p.color[k] = j["color"].at(k).get<uint8_t>();
      if (j.contains("score")) p.score = j["score"].get<double>();
      if (j.contains("fragments")) p.fragments = j["fragments"].get<std::vector<int>>();
      if (j.contains("frames")) p.frames = j["frames"].get<std::vector<int>>();
      set.planes.push_back(std::move(p));
    } catch (const nlohmann::json::exception& e) {
      throw Error(where + ": " + e.what());
    }
  }
  validate_plane_set(set, path);
  return set;
}

}  // namespace uniplane::host
