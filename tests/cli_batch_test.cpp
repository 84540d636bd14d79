// `uniplane batch` through the executable on tiny synthetic rooms with the tiny network: shards run the
// scenes j mod n, one folder per scene with reconstruct's files and the per-fragment device memory, the
// summary table and eval where the manifest names GT; a stale .partial-NAME is replaced, done scenes are
// skipped; device memory does not grow along the video; a bad manifest fails naming file and line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "tests/support/run_cli.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shell_quoted;

using test::read_json;

class CliBatch : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("cli-batch");
    // A video of three fragments and one of one.
    for (const auto& [seed, frames] : {std::pair{"13", "300"}, std::pair{"11", "40"}}) {
      const auto s =
          run_cli(UNIPLANE_CLI, "--no-cache synth --out " + shell_quoted(dir_->str()) +
                                    " --scenes 1 --seed " + seed + " --frames " + frames +
                                    " --width 64 --height 48 --samples 1 --no-shadows --no-photos");
      ASSERT_EQ(s.exit_code, 0) << s.output;
    }
    // Relative paths: from the manifest's folder. The synthetic scenes hold their own GT planes_mesh.ply.
    std::ofstream(*dir_ / "scenes.txt") << "# name scene [gt]\n"
                                        << "long synth_s13_000 synth_s13_000\n"
                                        << "short synth_s11_000   # no GT\n"
                                        << "again synth_s11_000 synth_s11_000\n";
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static test::CliResult batch(const std::string& out, const std::string& shard) {
    return run_cli(UNIPLANE_CLI, "--validation --no-cache batch " + shell_quoted(*dir_ / "scenes.txt") +
                                     " -o " + shell_quoted(out) + " --shard " + shard +
                                     " --config tiny --random-weights --no-previews");
  }
  static std::unique_ptr<test::TempDir> dir_;
};
std::unique_ptr<test::TempDir> CliBatch::dir_;

TEST_F(CliBatch, ShardsResumeSummariseAndEvaluate) {
  const std::string out = *dir_ / "out";
  // Shard 1/2 is scene 1 ("short"); a crashed earlier run left its partial folder.
  fs::create_directories(out + "/.partial-short");
  std::ofstream(out + "/.partial-short/planes.json") << "half";
  const auto one = batch(out, "1/2");
  ASSERT_EQ(one.exit_code, 0) << one.output;
  EXPECT_FALSE(test::has_validation_message(one.output)) << one.output;
  EXPECT_TRUE(fs::is_regular_file(out + "/short/run.json"));
  EXPECT_FALSE(fs::exists(out + "/.partial-short"));
  EXPECT_FALSE(fs::exists(out + "/long"));
  EXPECT_FALSE(fs::exists(out + "/again"));
  EXPECT_EQ(one.output.find("eval ("), std::string::npos) << "short has no GT";

  // Shard 0/2: scenes 0 and 2, then eval over both (each names GT).
  const auto zero = batch(out, "0/2");
  ASSERT_EQ(zero.exit_code, 0) << zero.output;
  EXPECT_NE(zero.output.find("shard 0/2 runs 2 of them"), std::string::npos) << zero.output;
  EXPECT_NE(zero.output.find("[1/2] long"), std::string::npos) << zero.output;
  EXPECT_NE(zero.output.find("[2/2] again"), std::string::npos) << zero.output;
  EXPECT_NE(zero.output.find("device memory: fragment peak"), std::string::npos) << zero.output;
  EXPECT_NE(zero.output.find("eval (2 scenes with GT)"), std::string::npos) << zero.output;
  for (const char* f : {"long/planes.json", "long/planes_mesh.ply", "long/run.json", "again/run.json",
                        "summary-shard-0-of-2.tsv", "summary-shard-1-of-2.tsv", "eval-shard-0-of-2.json"})
    EXPECT_TRUE(fs::is_regular_file(fs::path(out) / f)) << f;
  EXPECT_EQ(read_json(out + "/eval-shard-0-of-2.json").at("scenes").size(), 2u);
  const nlohmann::json run = read_json(out + "/long/run.json");
  EXPECT_EQ(run.at("command"), "batch");
  EXPECT_EQ(run.at("batch").at("name"), "long");
  EXPECT_EQ(run.at("batch").at("line").get<int>(), 2);

  // Device memory along the video: what stays allocated after each fragment never grows, and the peak so
  // far after fragment k is the peak after fragment 2 (within 5 %).
  const nlohmann::json& memory = run.at("device_memory");
  ASSERT_GE(memory.size(), 3u) << run.dump(1);
  uint64_t peak_so_far = 0, peak_after_2 = 0;
  for (size_t k = 0; k < memory.size(); ++k) {
    peak_so_far = std::max(peak_so_far, memory[k].at("peak_used_bytes").get<uint64_t>());
    if (k == 1) peak_after_2 = peak_so_far;
    if (k >= 1) {
      EXPECT_EQ(memory[k].at("used_bytes_after"), memory[1].at("used_bytes_after")) << k;
      EXPECT_EQ(memory[k].at("reserved_bytes_after"), memory[1].at("reserved_bytes_after")) << k;
      EXPECT_LE(double(peak_so_far), 1.05 * double(peak_after_2)) << k;
    }
  }
  EXPECT_GT(peak_after_2, 0u);

  // Again: everything of shard 0 is done, nothing is rewritten.
  const auto mtime = fs::last_write_time(out + "/long/run.json");
  const auto rerun = batch(out, "0/2");
  ASSERT_EQ(rerun.exit_code, 0) << rerun.output;
  EXPECT_NE(rerun.output.find("[1/2] long: " + out + "/long exists, skipped"), std::string::npos)
      << rerun.output;
  EXPECT_EQ(rerun.output.find("fragment 1/"), std::string::npos) << rerun.output;
  EXPECT_EQ(fs::last_write_time(out + "/long/run.json"), mtime);
}

// No scene is read: the manifest and --shard are checked before any Vulkan work.
TEST(CliBatchInput, ABadManifestOrShardFailsNamingItAndWritesNothing) {
  test::TempDir dir("cli-batch-bad");
  fs::create_directories(dir / "scene");
  const std::string manifest = dir / "bad.txt", good = dir / "good.txt", out = dir / "out";
  std::ofstream(manifest) << "ok scene\nbroken scene scene extra\n";
  std::ofstream(good) << "ok scene\n";
  const auto r = run_cli(UNIPLANE_CLI, "--no-cache batch " + shell_quoted(manifest) + " -o " +
                                           shell_quoted(out) + " --config tiny --random-weights");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find(manifest + ":2: expected \"NAME SCENE_DIR [GT_DIR]\", got 4 fields"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
  const auto shard =
      run_cli(UNIPLANE_CLI, "--no-cache batch " + shell_quoted(good) + " -o " + shell_quoted(out) +
                                " --shard 2/2 --config tiny --random-weights");
  EXPECT_NE(shard.exit_code, 0);
  EXPECT_NE(shard.output.find("--shard \"2/2\""), std::string::npos) << shard.output;
  EXPECT_FALSE(fs::exists(out));
}

}  // namespace
}  // namespace uniplane
