// The same input gives the same output bytes on the same device: synth, gt, detect and a few training
// steps each run twice into the same folder (the first run's folder moved aside, so paths written into
// the outputs agree) and every file is compared byte for byte, except what is a measurement by nature:
// wall times and the device's memory figures in run.json / summaries, and the per-step seconds of the
// loss curve. Those files are compared with their timing fields removed. A safetensors checkpoint is
// compared whole: its tensors and its metadata.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shell_quoted;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Keys whose values are measurements (times, device memory) rather than results.
bool measured_key(const std::string& k) {
  if (k == "ms") return true;
  for (const char* part : {"_ms", "_s", "seconds", "time", "memory", "mib", "bytes", "elapsed", "eta"})
    if (k.find(part) != std::string::npos) return true;
  return false;
}

void drop_measurements(nlohmann::json& j) {
  if (j.is_object()) {
    for (auto it = j.begin(); it != j.end();) {
      if (measured_key(it.key())) {
        it = j.erase(it);
      } else {
        drop_measurements(*it);
        ++it;
      }
    }
  } else if (j.is_array()) {
    for (auto& v : j) drop_measurements(v);
  }
}

// A CSV without the columns whose header names a measurement.
std::string drop_measured_columns(const std::string& csv) {
  std::istringstream in(csv);
  std::string line, out;
  std::vector<bool> keep;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string c; std::getline(ls, c, ',');) cells.push_back(c);
    if (keep.empty())
      for (const auto& c : cells) keep.push_back(!measured_key(c));
    for (size_t i = 0; i < cells.size(); ++i)
      if (i >= keep.size() || keep[i]) out += cells[i] + ",";
    out += "\n";
  }
  return out;
}

std::set<std::string> files(const fs::path& root) {
  std::set<std::string> out;
  for (const auto& e : fs::recursive_directory_iterator(root))
    if (e.is_regular_file()) out.insert(fs::relative(e.path(), root).string());
  return out;
}

// Runs `args` (writing into `out`) twice under the validation layer and compares what the runs wrote;
// returns the files compared.
size_t expect_same_outputs(const std::string& out, const std::string& args) {
  const auto first = run_cli(UNIPLANE_CLI, "--validation " + args);
  EXPECT_EQ(first.exit_code, 0) << first.output;
  EXPECT_FALSE(test::has_validation_message(first.output)) << first.output;
  const std::string moved = out + ".first";
  fs::rename(out, moved);
  const auto second = run_cli(UNIPLANE_CLI, "--validation " + args);
  EXPECT_EQ(second.exit_code, 0) << second.output;
  EXPECT_FALSE(test::has_validation_message(second.output)) << second.output;
  const auto a = files(moved), b = files(out);
  EXPECT_EQ(a, b) << "the runs wrote different files";
  size_t compared = 0;
  for (const auto& f : a) {
    if (!b.count(f)) continue;
    std::string x = read_all(fs::path(moved) / f), y = read_all(fs::path(out) / f);
    const std::string ext = fs::path(f).extension().string();
    const std::string name = fs::path(f).filename().string();
    if (name == "run.json" || name.rfind("summary", 0) == 0 || name.rfind("eval-shard", 0) == 0) {
      if (ext == ".json") {
        auto jx = nlohmann::json::parse(x), jy = nlohmann::json::parse(y);
        drop_measurements(jx);
        drop_measurements(jy);
        x = jx.dump(1);
        y = jy.dump(1);
      }
    } else if (ext == ".csv") {
      x = drop_measured_columns(x);
      y = drop_measured_columns(y);
    }
    EXPECT_TRUE(x == y) << f << " differs between two runs of the same input";
    ++compared;
  }
  fs::remove_all(moved);
  return compared;
}

class CliDeterminism : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("cli-determinism");
    const auto s = run_cli(UNIPLANE_CLI, "--no-cache synth --out " + shell_quoted(dir_->str()) +
                                             " --scenes 1 --seed 17 --frames 30 --width 64 --height 48"
                                             " --samples 1 --no-shadows --no-photos");
    ASSERT_EQ(s.exit_code, 0) << s.output;
    // Short synthetic training scenes and no validation scenes: a step takes seconds.
    std::ofstream(*dir_ / "data.json") << R"({"val_scenes": 0, "scene_frames": 60, "photos": false})";
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static std::string scene() { return *dir_ / "synth_s17_000"; }
  static std::unique_ptr<test::TempDir> dir_;
};
std::unique_ptr<test::TempDir> CliDeterminism::dir_;

TEST_F(CliDeterminism, Synth) {
  const std::string out = *dir_ / "synth";
  const size_t n = expect_same_outputs(out, "--no-cache synth --out " + shell_quoted(out) +
                                                " --scenes 1 --seed 3 --frames 12 --width 48 --height 36"
                                                " --samples 4");
  EXPECT_GE(n, 12u * 3);  // rgb, depth, plane ids per frame at least
}

TEST_F(CliDeterminism, Gt) {
  const std::string out = *dir_ / "gt";
  const size_t n = expect_same_outputs(
      out, "--no-cache gt " + shell_quoted(scene()) + " --out " + shell_quoted(out) + " --voxel 0.04");
  EXPECT_GE(n, 3u);
}

TEST_F(CliDeterminism, Detect) {
  const std::string out = *dir_ / "detect";
  const size_t n = expect_same_outputs(
      out, "--no-cache detect " + shell_quoted(scene()) + " -o " + shell_quoted(out) + " --config tiny");
  EXPECT_GE(n, 3u);
}

TEST_F(CliDeterminism, Reconstruct) {
  const std::string out = *dir_ / "reconstruct";
  const size_t n = expect_same_outputs(out, "--no-cache reconstruct " + shell_quoted(scene()) + " -o " +
                                                shell_quoted(out) + " --config tiny --random-weights");
  EXPECT_GE(n, 5u);
}

TEST_F(CliDeterminism, TrainingSteps) {
  const std::string out = *dir_ / "train";
  const size_t n =
      expect_same_outputs(out, "--no-cache train --config tiny --data " + shell_quoted(*dir_ / "data.json") +
                                   " --out " + shell_quoted(out) + " --steps 2");
  EXPECT_GE(n, 2u);
  EXPECT_TRUE(fs::exists(out + "/model.safetensors"));
}

}  // namespace
}  // namespace uniplane
