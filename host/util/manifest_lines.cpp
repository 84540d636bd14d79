#include "host/util/manifest_lines.h"

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"

namespace uniplane::host {

namespace fs = std::filesystem;

std::string ManifestFile::resolve(const std::string& p) const {
  return fs::path(p).is_absolute() ? p : (fs::path(path).parent_path() / p).string();
}

std::string ManifestFile::at(const ManifestLine& line) const {
  return path + ":" + std::to_string(line.number) + ": ";
}

ManifestFile read_manifest_lines(const std::string& path, const std::string& what) {
  limits::check_file_size(path, limits::kMaxTextFileBytes, "the size of " + what);
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open " + what + " (missing or unreadable)");
  ManifestFile f;
  f.path = path;
  std::string line;
  for (int number = 1; std::getline(in, line); ++number) {
    if (const auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    ManifestLine l;
    l.number = number;
    for (std::string s; words >> s;) l.words.push_back(s);
    if (l.words.empty()) continue;
    if (f.lines.size() == limits::kMaxManifestEntries)
      throw limits::input_limit_error(path, "the number of entries of " + what, f.lines.size() + 1,
                                      limits::kMaxManifestEntries);
    f.lines.push_back(std::move(l));
  }
  if (in.bad()) throw Error(path + ": reading " + what + " failed");
  return f;
}

}  // namespace uniplane::host
