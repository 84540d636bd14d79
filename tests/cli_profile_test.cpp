// `uniplane profile` through the executable on a tiny synthetic room with the tiny network: the
// per-shader table, the peak device memory of every pipeline stage, the Chrome trace with its stage
// track; --shader-dir with an edited copy of a shader the pipeline runs (listed with a SPIR-V hash that
// differs from the embedded one) and with a syntax error (the run fails naming the file and line).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "tests/support/run_cli.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shell_quoted;

std::string identity_source() {
  std::ifstream in(fs::path(__FILE__).parent_path().parent_path() / "shaders/kernel_map/identity.comp");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// DIR/kernel_map/identity.comp = identity.comp (the 1x1x1 kernel map) with `from` replaced by `to`.
void write_identity(const std::string& dir, const std::string& from, const std::string& to) {
  std::string text = identity_source();
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, from.size(), to);
  fs::create_directories(dir + "/kernel_map");
  std::ofstream(dir + "/kernel_map/identity.comp") << text;
}

class CliProfile : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("cli-profile");
    const auto s = run_cli(UNIPLANE_CLI, "--no-cache synth --out " + shell_quoted(dir_->str()) +
                                             " --scenes 1 --seed 12 --frames 60 --width 64 --height 48 "
                                             "--samples 1 --no-shadows --no-photos");
    ASSERT_EQ(s.exit_code, 0) << s.output;
    scene_ = *dir_ / "synth_s12_000";
  }
  static void TearDownTestSuite() { dir_.reset(); }
  static test::CliResult profile(const std::string& global, const std::string& extra = "") {
    return run_cli(UNIPLANE_CLI, "--validation --no-cache " + global + " profile " + shell_quoted(scene_) +
                                     " --config tiny --random-weights --max-fragments 1" + extra);
  }
  static std::unique_ptr<test::TempDir> dir_;
  static std::string scene_;
};
std::unique_ptr<test::TempDir> CliProfile::dir_;
std::string CliProfile::scene_;

// One run checks the table, the stages, the trace and an edited shader taken from --shader-dir.
TEST_F(CliProfile, ShaderTableStageMemoryTraceAndAnEditedShader) {
  const std::string trace = *dir_ / "trace.json", edited = *dir_ / "edited";
  write_identity(edited, "nbr[i] = int(i);", "nbr[i] = int(i) | 0;");  // same results, other SPIR-V
  const auto r = profile("--shader-dir " + shell_quoted(edited), " --trace " + shell_quoted(trace));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;
  EXPECT_NE(r.output.find("GPU time per shader over 1 fragments"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("GFLOP/s"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\nkernel_map/identity "), std::string::npos)
      << r.output;  // a shader name, not an op name
  for (const char* stage : {"\ninputs ", "\nbackbone ", "\ncoarse_to_fine ", "\ndecoder ", "\nplanes "})
    EXPECT_NE(r.output.find(stage), std::string::npos) << stage << r.output;
  EXPECT_NE(r.output.find("kernel_map/identity <- " + edited + "/kernel_map/identity.comp (SPIR-V "),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("differs from embedded)"), std::string::npos) << r.output;

  std::ifstream in(trace);
  const nlohmann::json doc = nlohmann::json::parse(in);
  std::map<std::string, int> by_category;
  double backbone_peak = -1;
  for (const auto& e : doc.at("traceEvents")) {
    if (!e.contains("cat")) continue;
    ++by_category[e.at("cat").get<std::string>()];
    if (e.at("name") == "backbone") backbone_peak = e.at("args").at("peak_used_MiB").get<double>();
  }
  EXPECT_GT(by_category["dispatch"], 50);
  // "inputs" (uploads) and "planes" (host work) run no dispatch of their own: no span on the stage track.
  EXPECT_EQ(by_category["stage"], 3);
  EXPECT_GT(backbone_peak, 0);
}

TEST_F(CliProfile, ShaderDirWithASyntaxErrorFailsNamingTheLine) {
  const std::string broken = *dir_ / "broken";
  write_identity(broken, "nbr[i] = int(i);", "nbr[i] = int(i) +;");
  const auto r = profile("--shader-dir " + shell_quoted(broken));
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find(broken + "/kernel_map/identity.comp:12:"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace uniplane
