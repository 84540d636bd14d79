// A stuck device seen from the command line: with --fence-timeout-ms far below what a submission
// takes, `uniplane detect` ends soon with a non-zero exit and an error naming the timed-out wait and its
// submission, instead of hanging; it writes no result under a final name. A malformed value is an error
// naming the option.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>

#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shell_quoted;

TEST(CliFault, AStuckDeviceEndsWithAClearMessage) {
  test::TempDir dir("cli-fault");
  const auto s = run_cli(UNIPLANE_CLI, "--no-cache synth --out " + shell_quoted(dir.str()) +
                                           " --scenes 1 --seed 23 --frames 30 --width 64 --height 48"
                                           " --samples 1 --no-shadows --no-photos");
  ASSERT_EQ(s.exit_code, 0) << s.output;
  const std::string out = dir / "planes";
  const auto t0 = std::chrono::steady_clock::now();
  const test::CliResult r = run_cli(UNIPLANE_CLI, "--validation --no-cache --fence-timeout-ms 1 detect " +
                                                      shell_quoted(dir / "synth_s23_000") + " -o " +
                                                      shell_quoted(out) + " --config tiny");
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
  for (const char* bad : {"ten", "-5"}) {
    const auto r = run_cli(UNIPLANE_CLI, std::string("--no-cache --fence-timeout-ms ") + bad +
                                             " bench gemm --m 8 --n 8 --k 8 --repeats 1");
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("--fence-timeout-ms"), std::string::npos) << r.output;
  }
}

}  // namespace
}  // namespace uniplane
