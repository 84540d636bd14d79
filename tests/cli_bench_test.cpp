// `uniplane bench gemm --tile` through the real executable: a forced rotation tile is the one that runs
// (its description is printed and the result matches Eigen, else the command fails; validation on, no
// message), and malformed or out-of-range tiles exit non-zero with one line naming the option and the rule.
// `uniplane bench decoder` with a tiny JSON config runs every pass; an unknown preset is refused.
// `uniplane bench raster` on tiny odd sizes: every run printed, the forward agrees with the CPU peer; a
// malformed size is refused.
// `uniplane bench train-step` on the tiny preset: every stage is timed, the profiled step's backward is
// split per forward stage, each with its own dispatches, and the device time fits in the step.
// `uniplane bench multiview-cue` on a room whose wall is textured and seen from 2 m apart: the colour
// std across the views is smallest at the true depth and grows off it (the renderer, K and poses agree);
// bad arguments are refused.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

using test::run_cli;

TEST(CliBench, GemmRunsTheForcedTile) {
  const auto r = run_cli(UNIPLANE_CLI,
                         "--validation --no-cache bench gemm --m 45 --n 37 --k 29 --path packed "
                         "--tile 16x8x12 --repeats 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;  // no validation message
  EXPECT_NE(r.output.find("rotate 16x8 rows x cols/subgroup, ku12"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("ratio shader / Eigen"), std::string::npos) << r.output;
}

TEST(CliBench, GemmRefusesBadTiles) {
  for (const std::string tile : {"abc", "12x16x8", "16x16x6", "16x0x8", "16x16x8x", "72x8x8"}) {
    SCOPED_TRACE(tile);
    const auto r = run_cli(UNIPLANE_CLI, "bench gemm --m 16 --n 16 --k 16 --repeats 1 --tile " + tile);
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("uniplane: error: bench gemm: --tile '" + tile + "'"), std::string::npos)
        << r.output;
    EXPECT_EQ(r.output.find("ratio shader"), std::string::npos) << "ran anyway: " << r.output;
  }
}

// A tiny decoder from a JSON config at two odd voxel counts: every line printed, validation quiet; a bad
// preset fails with the config's message.
TEST(CliBench, DecoderRunsATinyConfig) {
  test::TempDir dir("cli_bench_decoder");
  const std::string config = dir / "tiny.json";
  std::ofstream(config)
      << R"({"hidden": 12, "heads": 3, "layers": 2, "queries": 5, "ffn": 16, "embedding_channels": 8})";
  const auto r = run_cli(UNIPLANE_CLI, "--validation --no-cache bench decoder --preset " + config +
                                           " --voxels 37 --voxels 70 --repeats 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;
  EXPECT_NE(r.output.find("Nv = Nk = 37, 5 queries"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("Nv = Nk = 70, 5 queries"), std::string::npos) << r.output;
  size_t lines = 0;
  for (size_t at = r.output.find("ms/fragment"); at != std::string::npos;
       at = r.output.find("ms/fragment", at + 1))
    ++lines;
  EXPECT_EQ(lines, 4u) << r.output;  // forward and forward + backward at each size
  const auto bad = run_cli(UNIPLANE_CLI, "bench decoder --preset large --voxels 37");
  EXPECT_NE(bad.exit_code, 0) << bad.output;
  EXPECT_NE(bad.output.find("plane decoder config: cannot open 'large'"), std::string::npos) << bad.output;
}

TEST(CliBench, RasterTinyRuns) {
  const auto r = run_cli(UNIPLANE_CLI,
                         "--validation --no-cache bench raster --views 2 --planes 3,7 --sizes 17x11,9x5 "
                         "--bins 5 --repeats 1");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;
  size_t runs = 0;
  for (size_t at = r.output.find(" of 374\n"); at != std::string::npos;
       at = r.output.find(" of 374\n", at + 1))
    ++runs;
  EXPECT_EQ(runs, 2u) << r.output;  // 3 and 7 planes at 17x11, 2 views
  EXPECT_NE(r.output.find("0 of 90\n"), std::string::npos) << r.output;
  const auto bad = run_cli(UNIPLANE_CLI, "bench raster --sizes 17by11 --repeats 1");
  EXPECT_NE(bad.exit_code, 0) << bad.output;
  EXPECT_NE(bad.output.find("bench raster: size '17by11' is not WxH"), std::string::npos) << bad.output;
}

TEST(CliBench, TrainStepSplitsTheStepByStage) {
  const auto r =
      run_cli(UNIPLANE_CLI,
              "--validation --no-cache bench train-step --config tiny --steps 1 --warmup 0 --top-ops 5");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(r.output.find("VUID"), std::string::npos) << r.output;
  for (const std::string row : {"forward: backbone", "forward: level 0 U-Net", "forward: level 2 heads",
                                "losses + backward (one submission)", "optimizer (AdamW)"})
    EXPECT_NE(r.output.find("\n" + row + " "), std::string::npos) << row << "\n" << r.output;
  // Each forward stage's backward ran dispatches of its own (rows of the device table).
  const size_t device_table = r.output.find("device time per stage");
  ASSERT_NE(device_table, std::string::npos) << r.output;
  const std::string device = r.output.substr(device_table);
  for (const std::string row :
       {"forward: backbone", "forward: coarse to fine (all levels)", "losses", "loss backward",
        "decoder backward", "coarse_to_fine backward", "backbone backward", "optimizer (AdamW)"}) {
    std::string escaped;  // the row names hold parentheses
    for (char c : row) escaped += (c == '(' || c == ')') ? std::string("\\") + c : std::string(1, c);
    const std::regex re("\n" + escaped + " +([0-9.]+) +([0-9]+) ");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(device, m, re)) << row << "\n" << r.output;
    EXPECT_GT(std::stoi(m[2].str()), 0) << row << "\n" << r.output;
  }
  std::smatch m;
  ASSERT_TRUE(
      std::regex_search(r.output, m,
                        std::regex("the profiled step: ([0-9.]+) ms wall, ([0-9.]+) ms device time in "
                                   "([0-9]+) dispatches: the device is idle ([0-9.]+)%")))
      << r.output;
  EXPECT_GT(std::stod(m[2].str()), 0.0);
  // Device time cannot exceed the wall time of the step it was measured in (beyond timer rounding).
  EXPECT_LE(std::stod(m[2].str()), std::stod(m[1].str()) * 1.05 + 1.0) << r.output;
  EXPECT_LE(std::stod(m[4].str()), 100.0);
  EXPECT_NE(r.output.find("costliest ops"), std::string::npos) << r.output;
}

TEST(CliBench, MultiviewCueIsSmallestAtTheTrueDepth) {
  const auto r = run_cli(UNIPLANE_CLI,
                         "--validation bench multiview-cue --seed 900003 --scenes 1 --width 96 --height 72 "
                         "--frame-step 30");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;
  for (const std::string kind : {"floor", "wall"}) {
    SCOPED_TRACE(kind);
    const auto at = r.output.find("all scenes     " + kind);
    ASSERT_NE(at, std::string::npos) << r.output;
    std::istringstream row(r.output.substr(at + 15 + kind.size(), r.output.find('\n', at) - at));
    int64_t pixels = 0;
    std::vector<double> stds(7);
    double ratio = 0;
    row >> pixels;
    for (double& v : stds) row >> v;
    row >> ratio;
    ASSERT_TRUE(row) << r.output;
    EXPECT_GT(pixels, 100);
    for (size_t d = 0; d < stds.size(); ++d) {
      if (d == 3) continue;
      EXPECT_LT(stds[3], stds[d]) << "delta index " << d << " of " << r.output;
    }
    EXPECT_GT(ratio, 1.05) << r.output;
  }
  const auto bad = run_cli(UNIPLANE_CLI, "bench multiview-cue --scenes 0");
  EXPECT_NE(bad.exit_code, 0) << bad.output;
  EXPECT_NE(bad.output.find("--scenes must be >= 1"), std::string::npos) << bad.output;
}

}  // namespace
}  // namespace uniplane
