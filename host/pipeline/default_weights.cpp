#include "host/pipeline/default_weights.h"

#include <filesystem>
#include <system_error>

namespace uniplane::pipeline {

std::vector<std::string> default_weights_candidates() {
  namespace fs = std::filesystem;
  std::vector<std::string> out;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec && exe.has_parent_path()) {
    out.push_back(
        (exe.parent_path().parent_path() / "share" / "uniplane" / "models" / kBundledModelName).string());
    out.push_back((exe.parent_path().parent_path() / "models" / kBundledModelName).string());
  }
  out.push_back((fs::path(UNIPLANE_SOURCE_DIR) / "models" / kBundledModelName).string());
  return out;
}

std::string default_weights_path() {
  for (const std::string& c : default_weights_candidates()) {
    std::error_code ec;
    if (std::filesystem::is_regular_file(c, ec)) return c;
  }
  return "";
}

}  // namespace uniplane::pipeline
