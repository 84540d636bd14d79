// A stuck device seen from the command line: with UNIPLANE_FENCE_TIMEOUT_MS far below what a submission
// takes, `uniplane detect` ends soon with a non-zero exit and an error naming the timed-out wait and its
// submission, instead of hanging; it writes no result under a final name. A malformed value is an error
// naming the variable.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>

#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shell_quoted;

// Sets an environment variable for the commands the test runs, and removes it after.
class ScopedEnv {
 public:
  ScopedEnv(const char* name, const char* value) : name_(name) { setenv(name, value, 1); }
  ~ScopedEnv() { unsetenv(name_); }
  ScopedEnv(const ScopedEnv&) = delete;
  ScopedEnv& operator=(const ScopedEnv&) = delete;

 private:
  const char* name_;
};

TEST(CliFault, AStuckDeviceEndsWithAClearMessage) {
  test::TempDir dir("cli-fault");
  const auto s = run_cli(UNIPLANE_CLI, "--no-cache synth --out " + shell_quoted(dir.str()) +
                                           " --scenes 1 --seed 23 --frames 30 --width 64 --height 48"
                                           " --samples 1 --no-shadows --no-photos");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const std::string out = dir / "planes";
  const auto t0 = std::chrono::steady_clock::now();
  test::CliResult r;
  {
    ScopedEnv timeout("UNIPLANE_FENCE_TIMEOUT_MS", "1");
    r = run_cli(UNIPLANE_CLI, "--validation --no-cache detect " + shell_quoted(dir / "synth_s23_000") +
                                  " -o " + shell_quoted(out) + " --config tiny");
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_LT(seconds, 60) << "the timed-out command took this long to end";
  EXPECT_NE(r.output.find("vkWaitForFences returned VK_TIMEOUT"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("waiting for a submission of "), std::string::npos)
      << "the error names what was waited for: " << r.output;
  EXPECT_NE(r.output.find("fence_timeout_ms = 1 ms"), std::string::npos) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;
  for (const char* f : {"planes.json", "planes.glb", "planes_mesh.ply", "run.json"})
    EXPECT_FALSE(fs::exists(fs::path(out) / f)) << f << " written by a run that failed";
}

TEST(CliFault, AMalformedTimeoutIsNamed) {
  ScopedEnv timeout("UNIPLANE_FENCE_TIMEOUT_MS", "ten");
  const auto r = run_cli(UNIPLANE_CLI, "--no-cache bench gemm --m 8 --n 8 --k 8 --repeats 1");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("UNIPLANE_FENCE_TIMEOUT_MS='ten'"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace uniplane
