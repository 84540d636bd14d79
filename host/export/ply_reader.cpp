#include "host/export/ply_reader.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <optional>
#include <sstream>
#include <vector>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"

namespace uniplane::host {

namespace {

enum class PlyType { i8, u8, i16, u16, i32, u32, f32, f64 };

struct Property {
  std::string name;
  PlyType type = PlyType::f32;
  bool is_list = false;
  PlyType count_type = PlyType::u8;
};

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
};

struct Header {
  bool binary = false;
  std::vector<Element> elements;
  size_t body_offset = 0;
};

size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::i8:
    case PlyType::u8:
      return 1;
    case PlyType::i16:
    case PlyType::u16:
      return 2;
    case PlyType::i32:
    case PlyType::u32:
    case PlyType::f32:
      return 4;
    case PlyType::f64:
      return 8;
  }
  return 0;
}

bool is_float(PlyType t) {
  return t == PlyType::f32 || t == PlyType::f64;
}

std::optional<PlyType> parse_type(const std::string& s) {
  if (s == "char" || s == "int8") return PlyType::i8;
  if (s == "uchar" || s == "uint8") return PlyType::u8;
  if (s == "short" || s == "int16") return PlyType::i16;
  if (s == "ushort" || s == "uint16") return PlyType::u16;
  if (s == "int" || s == "int32") return PlyType::i32;
  if (s == "uint" || s == "uint32") return PlyType::u32;
  if (s == "float" || s == "float32") return PlyType::f32;
  if (s == "double" || s == "float64") return PlyType::f64;
  return std::nullopt;
}

Header parse_header(const std::string& data, const std::string& path) {
  auto fail = [&](size_t line, const std::string& why) -> Error {
    return Error(path + ": PLY header line " + std::to_string(line) + ": " + why);
  };
  if (data.compare(0, 3, "ply") != 0 || data.size() < 4 || (data[3] != '\n' && data[3] != '\r'))
    throw Error(path + ": not a PLY file (it does not start with the line \"ply\")");
  Header h;
  bool have_format = false;
  size_t pos = 0, line_no = 0;
  while (true) {
    const size_t end = data.find('\n', pos);
    if (end == std::string::npos) throw Error(path + ": PLY header has no end_header line");
    if (end >= limits::kMaxPlyHeaderBytes)
      throw limits::input_limit_error(path, "the PLY header's size (bytes, without end_header)", end,
                                      limits::kMaxPlyHeaderBytes);
    std::string line = data.substr(pos, end - pos);
    pos = end + 1;
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream in(line);
    std::string word;
    in >> word;
    if (line_no == 1 || word.empty() || word == "comment" || word == "obj_info") continue;
    if (word == "end_header") break;
    if (word == "format") {
      std::string fmt, version;
      in >> fmt >> version;
      if (fmt == "ascii") {
        h.binary = false;
      } else if (fmt == "binary_little_endian") {
        h.binary = true;
      } else if (fmt == "binary_big_endian") {
        throw fail(line_no, "binary_big_endian PLY is not supported (convert it to little-endian or ASCII)");
      } else {
        throw fail(line_no, "unknown format \"" + fmt + "\"");
      }
      have_format = true;
    } else if (word == "element") {
      Element e;
      long long count = -1;
      if (!(in >> e.name >> count) || count < 0)
        throw fail(line_no, "malformed element line \"" + line + "\"");
      e.count = uint64_t(count);
      h.elements.push_back(std::move(e));
    } else if (word == "property") {
      if (h.elements.empty()) throw fail(line_no, "property before any element");
      Property p;
      std::string type;
      in >> type;
      if (type == "list") {
        std::string count_type, item_type;
        in >> count_type >> item_type >> p.name;
        const auto ct = parse_type(count_type), it = parse_type(item_type);
        if (!ct || !it || is_float(*ct) || p.name.empty())
          throw fail(line_no, "malformed list property \"" + line + "\"");
        p.is_list = true;
        p.count_type = *ct;
        p.type = *it;
      } else {
        const auto t = parse_type(type);
        in >> p.name;
        if (!t || p.name.empty()) throw fail(line_no, "unknown property type in \"" + line + "\"");
        p.type = *t;
      }
      h.elements.back().properties.push_back(p);
    } else {
      throw fail(line_no, "unexpected keyword \"" + word + "\"");
    }
  }
  if (!have_format) throw Error(path + ": PLY header has no format line");
  h.body_offset = pos;
  return h;
}

// Reads values one at a time from the body, binary little-endian or ASCII tokens, with bounds checks.
class BodyReader {
 public:
  BodyReader(const std::string& data, size_t offset, bool binary, const std::string& path)
      : data_(data), pos_(offset), binary_(binary), path_(path) {}

  double read(PlyType t, const std::string& where) {
    if (binary_) return read_binary(t, where);
    return read_ascii(t, where);
  }
  size_t remaining() const { return data_.size() - pos_; }

 private:
  double read_binary(PlyType t, const std::string& where) {
    const size_t n = type_size(t);
    if (pos_ + n > data_.size()) throw Error(path_ + ": the file ends inside " + where + " (truncated?)");
    const char* p = data_.data() + pos_;
    pos_ += n;
    // The host is little-endian (x86-64, ARM64), so the bytes copy straight into the value.
    switch (t) {
      case PlyType::i8:
        return double(int8_t(p[0]));
      case PlyType::u8:
        return double(uint8_t(p[0]));
      case PlyType::i16:
        return double(load<int16_t>(p));
      case PlyType::u16:
        return double(load<uint16_t>(p));
      case PlyType::i32:
        return double(load<int32_t>(p));
      case PlyType::u32:
        return double(load<uint32_t>(p));
      case PlyType::f32:
        return double(load<float>(p));
      case PlyType::f64:
        return load<double>(p);
    }
    return 0.0;
  }

  template <typename T>
  static T load(const char* p) {
    T v;
    std::memcpy(&v, p, sizeof(T));
    return v;
  }

  double read_ascii(PlyType t, const std::string& where) {
    while (pos_ < data_.size() && std::isspace(static_cast<unsigned char>(data_[pos_]))) ++pos_;
    if (pos_ >= data_.size()) throw Error(path_ + ": the file ends inside " + where + " (truncated?)");
    const char* begin = data_.c_str() + pos_;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(begin, &end);
    if (end == begin || (end && *end != '\0' && !std::isspace(static_cast<unsigned char>(*end))))
      throw Error(path_ + ": " + where + " is not a number");
    // An integer property is a finite whole number (inf or nan would later be cast to an integer).
    if (!is_float(t) && !(std::isfinite(v) && v == std::floor(v)))
      throw Error(path_ + ": " + where + " should be an integer");
    pos_ += size_t(end - begin);
    return v;
  }

  const std::string& data_;
  size_t pos_;
  bool binary_;
  const std::string& path_;
};

std::string slurp(const std::string& path) {
  limits::check_file_size(path, limits::kMaxPlyFileBytes, "the size of a PLY file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open the file (missing or unreadable)");
  std::string data((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(path + ": reading failed");
  return data;
}

// The fewest body bytes one row of `e` can take: guards reservations against corrupt counts.
size_t min_row_bytes(const Element& e, bool binary) {
  size_t n = 0;
  for (const auto& p : e.properties)
    n += binary ? (p.is_list ? type_size(p.count_type) : type_size(p.type)) : 2;
  return std::max<size_t>(n, 1);
}

// A value read as an index or id, for messages: whole numbers as integers, anything else (a float type's
// fraction, inf, nan, beyond int64) as a double, without an undefined cast.
std::string index_text(double v) {
  if (std::isfinite(v) && v == std::floor(v) && std::abs(v) < 9e18)
    return std::to_string(static_cast<long long>(v));
  return std::to_string(v);
}

uint8_t color_byte(double v, PlyType t) {
  if (is_float(t)) v *= 255.0;  // float colours are in [0, 1]
  return uint8_t(std::lround(std::clamp(v, 0.0, 255.0)));
}

}  // namespace

PlyMesh read_ply(const std::string& path) {
  return parse_ply(slurp(path), path);
}

PlyMesh parse_ply(const std::string& data, const std::string& path) {
  const Header h = parse_header(data, path);
  BodyReader body(data, h.body_offset, h.binary, path);
  PlyMesh mesh;
  bool have_vertices = false;
  for (const auto& e : h.elements) {
    const bool is_vertex = e.name == "vertex", is_face = e.name == "face";
    if (is_vertex && e.count > limits::kMaxPlyVertices)
      throw limits::input_limit_error(path, "the vertex count", e.count, limits::kMaxPlyVertices);
    if (is_face && e.count > limits::kMaxPlyFaces)
      throw limits::input_limit_error(path, "the face count", e.count, limits::kMaxPlyFaces);
    if (e.count > body.remaining() / min_row_bytes(e, h.binary) + 1)
      throw Error(path + ": element \"" + e.name + "\" claims " + std::to_string(e.count) +
                  " rows, more than the file can hold (truncated or corrupt)");
    int ix = -1, iy = -1, iz = -1, ir = -1, ig = -1, ib = -1, il = -1, iface = -1;
    for (size_t k = 0; k < e.properties.size(); ++k) {
      const auto& n = e.properties[k].name;
      const int ki = int(k);
      if (e.properties[k].is_list) {
        if (is_face && (n == "vertex_indices" || n == "vertex_index")) iface = ki;
        continue;
      }
      if (n == "x") ix = ki;
      if (n == "y") iy = ki;
      if (n == "z") iz = ki;
      if (n == "red" || n == "r") ir = ki;
      if (n == "green" || n == "g") ig = ki;
      if (n == "blue" || n == "b") ib = ki;
      if ((n == "plane_id" || n == "label") && !is_float(e.properties[k].type)) il = ki;
    }
    if (is_vertex) {
      if (ix < 0 || iy < 0 || iz < 0) throw Error(path + ": the vertex element lacks x, y or z");
      have_vertices = true;
      mesh.vertices.reserve(e.count);
      if (ir >= 0 && ig >= 0 && ib >= 0) mesh.colors.reserve(e.count);
      if (il >= 0) mesh.labels.reserve(e.count);
    }
    if (is_face && iface < 0) throw Error(path + ": the face element has no vertex_indices list");
    std::vector<double> values(e.properties.size());
    std::vector<int> polygon;
    for (uint64_t row = 0; row < e.count; ++row) {
      const std::string where = e.name + " " + std::to_string(row);
      for (size_t k = 0; k < e.properties.size(); ++k) {
        const auto& p = e.properties[k];
        if (!p.is_list) {
          values[k] = body.read(p.type, where + " property " + p.name);
          continue;
        }
        const double count = body.read(p.count_type, where + " list length");
        if (count < 0 || count > double(body.remaining()))
          throw Error(path + ": " + where + " has an invalid list length " + std::to_string(count));
        if (count > double(limits::kMaxPlyListLength))
          throw limits::input_limit_error(path, where + " list length", uint64_t(count),
                                          limits::kMaxPlyListLength);
        if (int(k) == iface) polygon.resize(size_t(count));
        for (size_t c = 0; c < size_t(count); ++c) {
          const double item = body.read(p.type, where + " list item");
          if (int(k) == iface) {
            if (!(item >= 0 && item < double(mesh.vertices.size())))
              throw Error(path + ": " + where + " refers to vertex " + index_text(item) +
                          " but the mesh has " + std::to_string(mesh.vertices.size()) + " vertices");
            polygon[c] = int(item);
          }
        }
      }
      if (is_vertex) {
        const Eigen::Vector3d v(values[ix], values[iy], values[iz]);
        if (!v.allFinite())
          throw Error(path + ": vertex " + std::to_string(row) + " has a non-finite coordinate");
        mesh.vertices.push_back(v);
        if (ir >= 0 && ig >= 0 && ib >= 0)
          mesh.colors.push_back({color_byte(values[ir], e.properties[ir].type),
                                 color_byte(values[ig], e.properties[ig].type),
                                 color_byte(values[ib], e.properties[ib].type)});
        if (il >= 0) {
          // A u32 or an ASCII label can exceed int (the cast would be undefined).
          const double label = values[il];
          if (!(label >= double(std::numeric_limits<int>::min()) &&
                label <= double(std::numeric_limits<int>::max())))
            throw Error(path + ": vertex " + std::to_string(row) + " has the plane id " + index_text(label) +
                        ", outside the range of int");
          mesh.labels.push_back(int(label));
        }
      } else if (is_face) {
        if (polygon.size() < 3)
          throw Error(path + ": " + where + " has " + std::to_string(polygon.size()) +
                      " corners (needs >= 3)");
        for (size_t c = 1; c + 1 < polygon.size(); ++c)
          mesh.faces.emplace_back(polygon[0], polygon[c], polygon[c + 1]);
      }
    }
  }
  if (!have_vertices) throw Error(path + ": the PLY file has no vertex element");
  return mesh;
}

}  // namespace uniplane::host
