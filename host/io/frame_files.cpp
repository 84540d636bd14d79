#include "host/io/frame_files.h"

#include <cstdio>
#include <set>
#include <sstream>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"
#include "host/io/camera_files.h"

namespace uniplane::host {

namespace fs = std::filesystem;

std::map<long, std::string> list_numbered_files(const fs::path& dir, const std::string& prefix,
                                                const std::string& suffix) {
  std::map<long, std::string> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() <= prefix.size() + suffix.size()) continue;
    if (name.compare(0, prefix.size(), prefix) != 0) continue;
    if (name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - suffix.size());
    if (digits.empty() || digits.size() > 12 || digits.find_first_not_of("0123456789") != std::string::npos)
      continue;
    const long number = std::stol(digits);
    if (out.size() == limits::kMaxFramesPerScene)
      throw limits::input_limit_error(dir.string(), "the number of " + prefix + "*" + suffix + " frame files",
                                      out.size() + 1, limits::kMaxFramesPerScene);
    const auto [it, inserted] = out.emplace(number, entry.path().string());
    if (!inserted)
      throw Error(entry.path().string() + ": frame number " + std::to_string(number) +
                  " appears twice (also " + it->second + ")");
  }
  if (ec) throw Error(dir.string() + ": cannot list the folder: " + ec.message());
  return out;
}

std::string six_digits(long n) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06ld", n);
  return buf;
}

NumberedFiles find_numbered_files(const fs::path& dir, const std::string& prefix,
                                  std::initializer_list<const char*> suffixes, bool padded_names) {
  NumberedFiles first;
  for (const char* suffix : suffixes) {
    NumberedFiles f;
    f.files = list_numbered_files(dir, prefix, suffix);
    f.expected_path = [dir, prefix, s = std::string(suffix), padded_names](long n) {
      return (dir / (prefix + (padded_names ? six_digits(n) : std::to_string(n)) + s)).string();
    };
    if (!f.files.empty()) return f;
    if (!first.expected_path) first = std::move(f);
  }
  return first;
}

std::vector<FrameFiles> pair_frame_files(const NumberedFiles& color, const NumberedFiles& depth,
                                         const NumberedFiles& pose,
                                         const std::function<std::string(long)>& id_of) {
  std::set<long> numbers;
  for (const auto& [n, _] : color.files) numbers.insert(n);
  for (const auto& [n, _] : pose.files) numbers.insert(n);
  const bool any_depth = !depth.files.empty();
  std::vector<FrameFiles> out;
  for (long n : numbers) {
    FrameFiles f;
    f.number = n;
    f.id = id_of(n);
    const auto c = color.files.find(n);
    const auto p = pose.files.find(n);
    if (c == color.files.end())
      throw Error(color.expected_path(n) + ": colour image is missing (frame " + f.id + " has a pose file " +
                  p->second + ")");
    if (p == pose.files.end())
      throw Error(pose.expected_path(n) + ": pose file is missing (frame " + f.id + " has a colour image " +
                  c->second + ")");
    f.color = c->second;
    f.pose = p->second;
    if (any_depth) {
      const auto d = depth.files.find(n);
      if (d == depth.files.end())
        throw Error(depth.expected_path(n) + ": depth image is missing (other frames have depth)");
      f.depth = d->second;
    }
    out.push_back(std::move(f));
  }
  return out;
}

void assemble_frames(const std::vector<FrameFiles>& files, const FrameAssembly& how, Scene& scene) {
  std::vector<std::string> invalid;
  for (const auto& f : files) {
    const PoseFileContents contents = read_pose_file(f.pose);
    if (!contents.finite && how.skip_non_finite_poses) {
      invalid.push_back(f.id);
      scene.skipped.push_back({f.id, "invalid pose (inf/nan) in " + f.pose});
      continue;
    }
    if (!contents.finite)
      throw Error(f.pose + ":" + std::to_string(contents.first_non_finite_line) +
                  ": pose holds inf or nan; a pose must be finite");
    Frame frame;
    frame.id = f.id;
    frame.timestamp_s = how.fps > 0 ? f.number / how.fps : 0.0;
    frame.K = how.K;
    frame.K_depth = how.K_depth;
    frame.pose = check_rigid_pose(contents.matrix, f.pose);
    frame.color_path = f.color;
    frame.depth_path = f.depth;
    frame.pose_source = f.pose;
    scene.frames.push_back(std::move(frame));
  }
  if (!invalid.empty()) {
    std::ostringstream w;
    w << "skipped " << invalid.size() << " of " << files.size()
      << " frames whose pose is invalid (inf/nan, untracked): frames ";
    const size_t shown = std::min<size_t>(invalid.size(), 8);
    for (size_t i = 0; i < shown; ++i) w << (i ? ", " : "") << invalid[i];
    if (shown < invalid.size()) w << ", ...";
    scene.warnings.push_back(w.str());
  }
}

}  // namespace uniplane::host
