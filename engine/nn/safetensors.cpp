#include "engine/nn/safetensors.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <system_error>

#include "engine/util/atomic_file.h"
#include "engine/util/error.h"
#include "engine/util/input_limits.h"

namespace uniplane::nn {

static_assert(std::endian::native == std::endian::little, "safetensors data are little-endian");

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& rule) {
  throw Error(source + ": not a valid safetensors file: " + rule);
}

constexpr StoredType kStoredTypes[] = {StoredType::f64,    StoredType::f32, StoredType::f16, StoredType::bf16,
                                       StoredType::i64,    StoredType::i32, StoredType::i16, StoredType::i8,
                                       StoredType::u64,    StoredType::u32, StoredType::u16, StoredType::u8,
                                       StoredType::boolean};

bool parse_dtype(const std::string& s, StoredType& out) {
  for (StoredType t : kStoredTypes)
    if (s == safetensors_dtype_name(t)) {
      out = t;
      return true;
    }
  return false;
}

std::string dtype_list() {
  std::string out;
  for (StoredType t : kStoredTypes) out += std::string(out.empty() ? "" : ", ") + safetensors_dtype_name(t);
  return out;
}

struct Entry {
  std::string name;
  StoredType dtype;
  Shape shape;
  uint64_t begin, end;
};

Entry parse_entry(const std::string& source, const std::string& name, const nlohmann::json& v,
                  uint64_t data_size) {
  const std::string where = "tensor '" + name + "': ";
  if (!v.is_object()) fail(source, where + "the header entry is not an object");
  for (const char* key : {"dtype", "shape", "data_offsets"})
    if (!v.contains(key)) fail(source, where + "missing \"" + key + "\"");
  Entry e{name, StoredType::f32, {}, 0, 0};
  if (!v["dtype"].is_string() || !parse_dtype(v["dtype"].get<std::string>(), e.dtype))
    fail(source, where + "dtype " + v["dtype"].dump() + " is not one of " + dtype_list() +
                     " (F8 types are not supported)");
  if (!v["shape"].is_array()) fail(source, where + "\"shape\" is not an array");
  if (v["shape"].size() > limits::kMaxTensorRank)
    throw limits::input_limit_error(source, where + "the rank", v["shape"].size(), limits::kMaxTensorRank);
  uint64_t numel = 1;
  for (const auto& d : v["shape"]) {
    if (!d.is_number_unsigned())
      fail(source, where + "shape entry " + d.dump() + " is not a non-negative integer");
    const uint64_t n = d.get<uint64_t>();
    if (n > limits::kMaxTensorDimension)
      throw limits::input_limit_error(source, where + "a dimension", n, limits::kMaxTensorDimension);
    // numel <= 2^60, so numel · 8 (the widest element) cannot wrap around in the size check below.
    if (n != 0 && numel > (uint64_t(1) << 60) / n)
      fail(source, where + "shape " + v["shape"].dump() + " overflows");
    numel *= n;
    e.shape.push_back(int64_t(n));
  }
  const auto& off = v["data_offsets"];
  if (!off.is_array() || off.size() != 2 || !off[0].is_number_unsigned() || !off[1].is_number_unsigned())
    fail(source, where + "\"data_offsets\" must be two non-negative integers, got " + off.dump());
  e.begin = off[0].get<uint64_t>();
  e.end = off[1].get<uint64_t>();
  if (e.begin > e.end || e.end > data_size)
    fail(source, where + "data_offsets [" + std::to_string(e.begin) + ", " + std::to_string(e.end) +
                     "] are outside the " + std::to_string(data_size) + " data bytes");
  if (e.end - e.begin != numel * stored_type_size(e.dtype))
    fail(source, where + "data_offsets cover " + std::to_string(e.end - e.begin) + " bytes, but shape " +
                     v["shape"].dump() + " of " + v["dtype"].get<std::string>() + " needs " +
                     std::to_string(numel * stored_type_size(e.dtype)));
  return e;
}

}  // namespace

size_t stored_type_size(StoredType t) {
  switch (t) {
    case StoredType::f64:
    case StoredType::i64:
    case StoredType::u64:
      return 8;
    case StoredType::f32:
    case StoredType::i32:
    case StoredType::u32:
      return 4;
    case StoredType::f16:
    case StoredType::bf16:
    case StoredType::i16:
    case StoredType::u16:
      return 2;
    case StoredType::i8:
    case StoredType::u8:
    case StoredType::boolean:
      return 1;
  }
  throw Error("safetensors: unknown stored type");
}

const char* safetensors_dtype_name(StoredType t) {
  switch (t) {
    case StoredType::f64:
      return "F64";
    case StoredType::f32:
      return "F32";
    case StoredType::f16:
      return "F16";
    case StoredType::bf16:
      return "BF16";
    case StoredType::i64:
      return "I64";
    case StoredType::i32:
      return "I32";
    case StoredType::i16:
      return "I16";
    case StoredType::i8:
      return "I8";
    case StoredType::u64:
      return "U64";
    case StoredType::u32:
      return "U32";
    case StoredType::u16:
      return "U16";
    case StoredType::u8:
      return "U8";
    case StoredType::boolean:
      return "BOOL";
  }
  return "?";
}

StoredType stored_type_of(DType t) {
  switch (t) {
    case DType::f32:
      return StoredType::f32;
    case DType::f16:
      return StoredType::f16;
    case DType::i32:
      return StoredType::i32;
    case DType::u32:
      return StoredType::u32;
  }
  throw Error("safetensors: unknown engine dtype");
}

const SafeTensor* SafeTensorsFile::find(const std::string& name) const {
  for (const SafeTensor& t : tensors)
    if (t.name == name) return &t;
  return nullptr;
}

void SafeTensorsFile::add(std::string name, StoredType dtype, Shape shape, const void* data) {
  SafeTensor t{std::move(name), dtype, std::move(shape), {}};
  t.data.resize(size_t(shape_numel(t.shape)) * stored_type_size(dtype));
  if (!t.data.empty()) std::memcpy(t.data.data(), data, t.data.size());
  tensors.push_back(std::move(t));
}

std::string encode_safetensors(const SafeTensorsFile& file) {
  nlohmann::json header = nlohmann::json::object();
  std::set<std::string> names;
  uint64_t offset = 0;
  for (const SafeTensor& t : file.tensors) {
    if (t.name.empty() || t.name == "__metadata__" || !names.insert(t.name).second)
      throw Error("safetensors: tensor name '" + t.name + "' is empty, reserved or repeated");
    if (t.data.size() != size_t(shape_numel(t.shape)) * stored_type_size(t.dtype))
      throw Error("safetensors: tensor '" + t.name + "' has " + std::to_string(t.data.size()) +
                  " bytes for shape " + shape_string(t.shape));
    header[t.name] = {{"dtype", safetensors_dtype_name(t.dtype)},
                      {"shape", t.shape},
                      {"data_offsets", {offset, offset + t.data.size()}}};
    offset += t.data.size();
  }
  if (!file.metadata.empty()) header["__metadata__"] = file.metadata;
  std::string json = header.dump();
  json.append((8 - json.size() % 8) % 8, ' ');  // so the data start 8-byte aligned
  std::string out(8, '\0');
  const uint64_t n = json.size();
  std::memcpy(out.data(), &n, 8);
  out += json;
  for (const SafeTensor& t : file.tensors)
    out.append(reinterpret_cast<const char*>(t.data.data()), t.data.size());
  return out;
}

SafeTensorsFile decode_safetensors(std::string_view bytes, const std::string& source) {
  if (bytes.size() < 8)
    fail(source,
         "truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the 8-byte header length");
  uint64_t n = 0;
  std::memcpy(&n, bytes.data(), 8);
  if (n > limits::kMaxSafetensorsHeaderBytes)
    throw limits::input_limit_error(source, "the header length", n, limits::kMaxSafetensorsHeaderBytes);
  if (n > bytes.size() - 8)
    fail(source, "truncated: the header needs " + std::to_string(n) + " bytes, the file has " +
                     std::to_string(bytes.size() - 8) + " after the length");
  const std::string_view text = bytes.substr(8, n);
  if (text.empty() || text[0] != '{') fail(source, "the header does not start with '{'");
  nlohmann::json header;
  try {
    header = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    fail(source, std::string("the header is not valid JSON: ") + e.what());
  }
  if (!header.is_object()) fail(source, "the header is not a JSON object");
  const uint64_t data_size = bytes.size() - 8 - n;
  SafeTensorsFile file;
  std::vector<Entry> entries;
  for (const auto& [key, value] : header.items()) {
    if (key == "__metadata__") {
      if (!value.is_object()) fail(source, "__metadata__ is not an object");
      for (const auto& [mk, mv] : value.items()) {
        if (!mv.is_string()) fail(source, "__metadata__ value of '" + mk + "' is not a string");
        file.metadata[mk] = mv.get<std::string>();
      }
      continue;
    }
    entries.push_back(parse_entry(source, key, value, data_size));
  }
  // The tensors must tile the data exactly.
  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return a.begin != b.begin ? a.begin < b.begin : a.end < b.end;
  });
  uint64_t expect = 0;
  for (const Entry& e : entries) {
    if (e.begin != expect)
      fail(source, "tensor '" + e.name + "' starts at data byte " + std::to_string(e.begin) +
                       " but the previous " + "tensor ends at " + std::to_string(expect) +
                       " (gaps and overlaps are not allowed)");
    expect = e.end;
  }
  if (expect != data_size)
    fail(source, "the tensors cover " + std::to_string(expect) + " data bytes, but the file has " +
                     std::to_string(data_size) + " (truncated, or trailing bytes)");
  const char* data = bytes.data() + 8 + n;
  for (const Entry& e : entries)
    file.tensors.push_back({e.name, e.dtype, e.shape, std::vector<uint8_t>(data + e.begin, data + e.end)});
  return file;
}

void write_bytes_atomically(const std::string& path, std::string_view bytes) {
  write_file_atomically(
      path, [&](std::ostream& o) { o.write(bytes.data(), std::streamsize(bytes.size())); }, /*binary=*/true);
}

void save_safetensors(const std::string& path, const SafeTensorsFile& file) {
  write_bytes_atomically(path, encode_safetensors(file));
}

SafeTensorsFile load_safetensors(const std::string& path) {
  limits::check_file_size(path, limits::kMaxSafetensorsFileBytes);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(path + ": cannot open for reading");
  std::ostringstream s;
  s << in.rdbuf();
  if (in.bad()) throw Error(path + ": read error");
  return decode_safetensors(s.str(), path);
}

}  // namespace uniplane::nn
