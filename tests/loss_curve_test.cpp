// Loss-curve output (host/util/loss_curve): the CSV's exact text, a PNG that decodes at the stated size
// with the curve drawn, and refusals of inconsistent input.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <sstream>

#include "engine/util/error.h"
#include "host/util/loss_curve.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;

host::LossCurve sample_curve() {
  host::LossCurve c;
  c.loss_names = {"mse", "bce"};
  for (int s = 0; s < 50; ++s)
    c.add(s, {1.0 / (1 + s), 0.5 * std::exp(-0.1 * s)}, 1e-3 * (s + 1) / 50.0, 2.5);
  return c;
}

TEST(LossCurve, WritesCsvAndPng) {
  const fs::path dir = fs::temp_directory_path() / ("uniplane_curve_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const host::LossCurve c = sample_curve();
  host::write_loss_curve_csv((dir / "c.csv").string(), c);
  host::write_loss_curve_png((dir / "c.png").string(), c, "test");
  std::ifstream in(dir / "c.csv");
  std::string header, first, second;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(header, "step,mse,bce,lr,step_ms");
  EXPECT_EQ(first, "0,1,0.5,2e-05,2.5000");
  EXPECT_EQ(second, "1,0.5,0.452418709,4e-05,2.5000");
  const cv::Mat img = cv::imread((dir / "c.png").string(), cv::IMREAD_COLOR);
  ASSERT_FALSE(img.empty());
  EXPECT_EQ(img.cols, 960);
  EXPECT_EQ(img.rows, 540);
  // Something other than white and black was drawn (the coloured loss lines).
  int coloured = 0;
  for (int y = 0; y < img.rows; ++y)
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      coloured += (p[0] != p[1] || p[1] != p[2]) ? 1 : 0;
    }
  EXPECT_GT(coloured, 500);
  fs::remove_all(dir);
}

TEST(LossCurve, RefusesInconsistentInput) {
  host::LossCurve c;
  c.loss_names = {"a"};
  EXPECT_THROW(c.add(0, {1.0, 2.0}, 0.1, 1.0), Error);
  EXPECT_THROW(host::write_loss_curve_png("/tmp/never_written.png", c, "empty"), Error);
  EXPECT_FALSE(fs::exists("/tmp/never_written.png"));
}

// A step that is not a whole int64 (nan, inf, 1e300: a cast of them is undefined) is refused, naming the
// file and the row.
TEST(LossCurve, RefusesAStepThatIsNotAnInteger) {
  const fs::path dir = fs::temp_directory_path() / ("uniplane_curve_bad_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / "c.csv").string();
  for (const char* step : {"nan", "inf", "1e300", "2.5"}) {
    std::ofstream(path) << "step,a,lr,step_ms\n0,1,0.1,2\n" << step << ",1,0.1,2\n";
    try {
      host::read_loss_curve_csv(path);
      ADD_FAILURE() << step << " was accepted";
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": row 3 has the step '" + step + "', not an integer"),
                std::string::npos)
          << e.what();
    }
  }
  std::ofstream(path) << "step,a,lr,step_ms\n0,1,0.1,2\n7,1,0.1,2\n";
  EXPECT_EQ(host::read_loss_curve_csv(path).step, (std::vector<int64_t>{0, 7}));
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uniplane
