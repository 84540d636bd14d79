#include "tests/support/complete_file.h"

#include <nlohmann/json.hpp>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

namespace uniplane::test {

namespace {

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

size_t scalar_bytes(const std::string& type) {
  if (type == "char" || type == "uchar" || type == "int8" || type == "uint8") return 1;
  if (type == "short" || type == "ushort" || type == "int16" || type == "uint16") return 2;
  if (type == "int" || type == "uint" || type == "float" || type == "int32" || type == "uint32" ||
      type == "float32")
    return 4;
  if (type == "double" || type == "float64") return 8;
  return 0;
}

uint64_t read_uint(const char* p, size_t bytes) {
  uint64_t v = 0;
  std::memcpy(&v, p, bytes);  // little endian
  return v;
}

struct PlyProperty {
  bool list = false;
  std::string count_type, type;
};
struct PlyElement {
  uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

std::string check_ply(const std::string& data) {
  const size_t end = data.find("end_header\n");
  if (data.rfind("ply\n", 0) != 0 || end == std::string::npos) return "no complete PLY header";
  std::istringstream header(data.substr(0, end));
  std::string line, format;
  std::vector<PlyElement> elements;
  while (std::getline(header, line)) {
    std::istringstream ls(line);
    std::string word;
    ls >> word;
    if (word == "format") {
      ls >> format;
    } else if (word == "element") {
      std::string name;
      PlyElement e;
      ls >> name >> e.count;
      elements.push_back(e);
    } else if (word == "property" && !elements.empty()) {
      PlyProperty p;
      std::string kind;
      ls >> kind;
      if (kind == "list") {
        p.list = true;
        ls >> p.count_type >> p.type;
      } else {
        p.type = kind;
      }
      elements.back().properties.push_back(p);
    }
  }
  size_t pos = end + std::strlen("end_header\n");
  if (format == "ascii") {
    uint64_t rows = 0;
    for (const auto& e : elements) rows += e.count;
    uint64_t lines = 0;
    for (size_t i = pos; i < data.size(); ++i) lines += data[i] == '\n';
    if (lines < rows)
      return "PLY body has " + std::to_string(lines) + " of " + std::to_string(rows) + " rows";
    return ends_with(data, "\n") ? "" : "PLY body does not end with a newline";
  }
  if (format != "binary_little_endian") return "PLY format '" + format + "' not checked";
  for (const auto& e : elements)
    for (uint64_t i = 0; i < e.count; ++i)
      for (const auto& p : e.properties) {
        if (!p.list) {
          pos += scalar_bytes(p.type);
          continue;
        }
        const size_t cb = scalar_bytes(p.count_type);
        if (pos + cb > data.size()) return "PLY body ends inside a list";
        pos += cb + read_uint(data.data() + pos, cb) * scalar_bytes(p.type);
      }
  if (pos != data.size())
    return "PLY body is " + std::to_string(data.size()) + " bytes, the header declares " +
           std::to_string(pos);
  return "";
}

std::string check_safetensors(const std::string& data) {
  if (data.size() < 8) return "shorter than the safetensors length prefix";
  const uint64_t n = read_uint(data.data(), 8);
  if (8 + n > data.size()) return "safetensors header runs past the end";
  const auto header = nlohmann::json::parse(data.substr(8, n), nullptr, false);
  if (header.is_discarded()) return "safetensors header is not JSON";
  uint64_t last = 0;
  for (const auto& [name, t] : header.items())
    if (name != "__metadata__") last = std::max<uint64_t>(last, t.at("data_offsets").at(1).get<uint64_t>());
  if (8 + n + last != data.size())
    return "safetensors data is " + std::to_string(data.size() - 8 - n) + " bytes, the header declares " +
           std::to_string(last);
  return "";
}

}  // namespace

std::string incomplete_reason(const std::string& path) {
  const std::string data = read_all(path);
  const std::string ext = std::filesystem::path(path).extension().string();
  if (data.empty()) return "empty";
  if (ext == ".json") return nlohmann::json::accept(data) ? "" : "not JSON";
  if (ext == ".png") {
    static const std::string iend("IEND\xae\x42\x60\x82", 8);
    return ends_with(data, iend) ? "" : "PNG without its IEND chunk";
  }
  if (ext == ".jpg" || ext == ".jpeg")
    return ends_with(data, "\xff\xd9") ? "" : "JPEG without its EOI marker";
  if (ext == ".ply") return check_ply(data);
  if (ext == ".glb") {
    if (data.size() < 12 || data.compare(0, 4, "glTF") != 0) return "no GLB header";
    const uint64_t length = read_uint(data.data() + 8, 4);
    return length == data.size() ? "" : "GLB header says " + std::to_string(length) + " bytes";
  }
  if (ext == ".safetensors") return check_safetensors(data);
  if (ext == ".csv" || ext == ".tsv" || ext == ".txt")
    return ends_with(data, "\n") ? "" : "text without its final newline";
  return "";
}

}  // namespace uniplane::test
