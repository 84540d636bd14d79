#include "host/eval/scene_list.h"

#include <algorithm>
#include <filesystem>
#include <set>

#include "engine/util/error.h"
#include "host/util/manifest_lines.h"

namespace uniplane::host {

namespace fs = std::filesystem;

std::vector<SceneInput> scenes_from_manifest(const std::string& path) {
  const ManifestFile f = read_manifest_lines(path, "the manifest");
  std::vector<SceneInput> scenes;
  std::set<std::string> names;
  for (const ManifestLine& l : f.lines) {
    const std::vector<std::string>& w = l.words;
    if (w.size() != 2 && w.size() != 3)
      throw Error(f.at(l) + "expected \"NAME PRED GT\" or \"PRED GT\", got " + std::to_string(w.size()) +
                  " fields");
    SceneInput s;
    s.pred = f.resolve(w[w.size() - 2]);
    s.gt = f.resolve(w[w.size() - 1]);
    s.name = w.size() == 3 ? w[0] : fs::path(w[1]).filename().string();
    if (!names.insert(s.name).second)
      throw Error(f.at(l) + "the scene name \"" + s.name + "\" appears twice");
    scenes.push_back(std::move(s));
  }
  if (scenes.empty()) throw Error(path + ": the manifest lists no scenes");
  return scenes;
}

std::vector<SceneInput> scenes_from_roots(const std::string& pred_root, const std::string& gt_root) {
  std::error_code ec;
  for (const auto* root : {&pred_root, &gt_root})
    if (!fs::is_directory(*root, ec)) throw Error(*root + ": not a directory");
  // A scene is a directory (holding planes_mesh.ply) or a .ply file; its name is the stem.
  auto scene_of = [](const fs::directory_entry& e) -> std::string {
    if (e.is_directory()) return e.path().filename().string();
    if (e.is_regular_file() && e.path().extension() == ".ply") return e.path().stem().string();
    return {};
  };
  std::vector<std::pair<std::string, std::string>> gt;  // name, path
  for (const auto& e : fs::directory_iterator(gt_root))
    if (const auto name = scene_of(e); !name.empty()) gt.emplace_back(name, e.path().string());
  std::sort(gt.begin(), gt.end());
  if (gt.empty()) throw Error(gt_root + ": no scene directories or .ply files");
  std::vector<SceneInput> scenes;
  for (const auto& [name, gt_path] : gt) {
    if (!scenes.empty() && scenes.back().name == name)
      throw Error(gt_root + ": scene \"" + name + "\" is both a directory and a .ply file");
    const fs::path dir = fs::path(pred_root) / name, file = fs::path(pred_root) / (name + ".ply");
    std::string pred;
    if (fs::is_directory(dir, ec))
      pred = dir.string();
    else if (fs::is_regular_file(file, ec))
      pred = file.string();
    else
      throw Error(pred_root + ": no prediction for GT scene \"" + name + "\" (expected " + dir.string() +
                  "/ or " + file.string() + ")");
    scenes.push_back({name, pred, gt_path});
  }
  return scenes;
}

}  // namespace uniplane::host
