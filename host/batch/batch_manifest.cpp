#include "host/batch/batch_manifest.h"

#include <cctype>
#include <filesystem>
#include <set>

#include "engine/util/error.h"
#include "host/util/manifest_lines.h"

namespace uniplane::host {

namespace {

namespace fs = std::filesystem;

bool valid_name(const std::string& n) {
  if (n.empty() || n[0] == '.') return false;
  for (unsigned char c : n)
    if (!std::isalnum(c) && c != '_' && c != '-' && c != '.') return false;
  return true;
}

bool parse_count(const std::string& s, size_t& out) {
  if (s.empty() || s.size() > 9) return false;
  for (unsigned char c : s)
    if (!std::isdigit(c)) return false;
  out = size_t(std::stoul(s));
  return true;
}

}  // namespace

BatchManifest read_batch_manifest(const std::string& path) {
  const ManifestFile f = read_manifest_lines(path, "the batch manifest");
  BatchManifest m;
  m.path = path;
  std::set<std::string> names;
  for (const ManifestLine& l : f.lines) {
    const std::vector<std::string>& w = l.words;
    const std::string at = f.at(l);
    if (w.size() != 2 && w.size() != 3)
      throw Error(at + "expected \"NAME SCENE_DIR [GT_DIR]\", got " + std::to_string(w.size()) + " fields");
    BatchScene s;
    s.name = w[0];
    s.line = l.number;
    if (!valid_name(s.name))
      throw Error(at + "the scene name \"" + s.name +
                  "\" must be letters, digits, '_', '-' or '.', not starting with '.' (it names the result "
                  "folder)");
    if (!names.insert(s.name).second) throw Error(at + "the scene name \"" + s.name + "\" appears twice");
    s.scene_dir = f.resolve(w[1]);
    std::error_code ec;
    if (!fs::is_directory(s.scene_dir, ec)) throw Error(at + "the scene " + s.scene_dir + " is not a folder");
    if (w.size() == 3) {
      s.gt_dir = f.resolve(w[2]);
      if (!fs::is_directory(s.gt_dir, ec))
        throw Error(at + "the ground truth " + s.gt_dir + " is not a folder");
    }
    m.scenes.push_back(std::move(s));
  }
  if (m.scenes.empty()) throw Error(path + ": the batch manifest lists no scenes");
  return m;
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !parse_count(text.substr(0, slash), s.index) ||
      !parse_count(text.substr(slash + 1), s.count) || s.count == 0 || s.index >= s.count)
    throw Error("--shard \"" + text + "\": expected i/n with 0 <= i < n (e.g. 0/4)");
  return s;
}

std::vector<size_t> shard_scenes(size_t scene_count, const Shard& s) {
  std::vector<size_t> out;
  for (size_t j = s.index; j < scene_count; j += s.count) out.push_back(j);
  return out;
}

}  // namespace uniplane::host
