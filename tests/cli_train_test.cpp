// `uniplane train` from the command line: a tiny run on the real 7-Scenes sample (its plane GT from
// `uniplane gt`) writes its model and curves, and bad input fails with a message naming the file or the
// rule, writing no run folder.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "tests/support/run_cli.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;
using test::run_cli;
using test::shell_quoted;

void write(const std::string& path, const std::string& text) {
  std::ofstream(path) << text;
}

TEST(CliTrain, RealScenesFromUniplaneGt) {
  const std::string scene = UNIPLANE_SHARED_DATA_DIR "/7scenes-redkitchen-50";
  if (!fs::is_directory(scene)) GTEST_SKIP() << scene << " is absent";
  test::TempDir dir("cli-train-real");
  const auto gt = run_cli(UNIPLANE_CLI, "--no-cache gt " + shell_quoted(scene) + " --out " +
                                            shell_quoted(dir / "gt") + " --no-color --voxel 0.04");
  ASSERT_EQ(gt.exit_code, 0) << gt.output;
  write(dir / "data.json", "{\"val_scenes\": 0, \"real_fraction\": 1.0, \"real\": [{\"scene\": \"" + scene +
                               "\", \"gt\": \"" + dir / "gt" + "\"}]}");
  const auto r = run_cli(UNIPLANE_CLI, "--validation --no-cache train --config tiny --data " +
                                           shell_quoted(dir / "data.json") + " --out " +
                                           shell_quoted(dir / "run") + " --steps 2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("step 2/2"), std::string::npos) << r.output;
  EXPECT_FALSE(test::has_validation_message(r.output)) << r.output;
  for (const char* f : {"model.safetensors", "loss.csv", "loss.png", "train_config.json"})
    EXPECT_TRUE(fs::exists(fs::path(dir / "run") / f)) << f;
}

TEST(CliTrain, BadInputNamesTheProblem) {
  test::TempDir dir("cli-train-bad");
  // A real scene whose GT folder does not exist: the error names it, and training stops.
  write(dir / "data.json", "{\"val_scenes\": 0, \"real_fraction\": 1.0, \"real\": [{\"scene\": \"" +
                               dir / "nosuch" + "\", \"gt\": \"" + dir / "nogt" + "\"}]}");
  const auto missing =
      run_cli(UNIPLANE_CLI, "--no-cache train --config tiny --data " + shell_quoted(dir / "data.json") +
                                " --out " + shell_quoted(dir / "run") + " --steps 1");
  EXPECT_NE(missing.exit_code, 0);
  EXPECT_NE(missing.output.find(dir / "nosuch"), std::string::npos) << missing.output;
  EXPECT_FALSE(fs::exists(dir / "run"));

  write(dir / "bad.json", "{\"real_fraction\": 0.5}");
  const auto fraction =
      run_cli(UNIPLANE_CLI, "--no-cache train --config tiny --data " + shell_quoted(dir / "bad.json") +
                                " --out " + shell_quoted(dir / "run2"));
  EXPECT_NE(fraction.exit_code, 0);
  EXPECT_NE(fraction.output.find("\"real\" scenes"), std::string::npos) << fraction.output;
  EXPECT_NE(fraction.output.find("bad.json"), std::string::npos) << fraction.output;
  EXPECT_FALSE(fs::exists(dir / "run2"));

  const auto resume = run_cli(UNIPLANE_CLI, "--no-cache train --resume " + shell_quoted(dir / "nowhere"));
  EXPECT_NE(resume.exit_code, 0);
  EXPECT_NE(resume.output.find("not a training run folder"), std::string::npos) << resume.output;

  const auto both = run_cli(UNIPLANE_CLI, "--no-cache train --out " + shell_quoted(dir / "x") + " --resume " +
                                              shell_quoted(dir / "y"));
  EXPECT_NE(both.exit_code, 0);
  EXPECT_NE(both.output.find("exactly one"), std::string::npos) << both.output;
}

}  // namespace
}  // namespace uniplane
