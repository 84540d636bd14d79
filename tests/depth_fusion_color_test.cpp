// Colour for TSDF fusion (host/gt/depth_fusion): a colour image at another resolution and intrinsics
// than the depth image is resampled onto the depth pixels along the same rays; a registered one is
// packed as is.
#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <random>

#include "engine/util/error.h"
#include "host/gt/depth_fusion.h"
#include "tests/support/temp_dir.h"

namespace uniplane {
namespace {

uint32_t pack(const cv::Vec3b& bgr) {
  return uint32_t(bgr[2]) | uint32_t(bgr[1]) << 8 | uint32_t(bgr[0]) << 16;
}

TEST(DepthFusionColor, ColourIsResampledOntoTheDepthPixels) {
  test::TempDir dir("fusion-color");
  const int W = 37, H = 23;  // depth size; the colour image is 2x, with K scaled to match
  std::mt19937 rng(4);
  cv::Mat small(H, W, CV_8UC3);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      small.at<cv::Vec3b>(y, x) = cv::Vec3b(uint8_t(rng()), uint8_t(rng()), uint8_t(rng()));
  cv::Mat big(2 * H, 2 * W, CV_8UC3);
  for (int y = 0; y < 2 * H; ++y)
    for (int x = 0; x < 2 * W; ++x) big.at<cv::Vec3b>(y, x) = small.at<cv::Vec3b>(y / 2, x / 2);
  ASSERT_TRUE(cv::imwrite(dir / "big.png", big) && cv::imwrite(dir / "small.png", small));

  host::Scene scene;
  scene.root = dir.str();
  scene.depth_width = W;
  scene.depth_height = H;
  host::Frame f;
  f.K_depth << 30, 0, 18.2, 0, 31, 11.3, 0, 0, 1;
  f.K = f.K_depth;
  f.K.row(0) *= 2;  // colour pixel (2u, 2v) is depth pixel (u, v): the top-left texel of its 2x2 block
  f.K.row(1) *= 2;
  f.pose.setIdentity();
  f.color_path = dir / "big.png";
  scene.frames.push_back(f);
  scene.width = 2 * W;
  scene.height = 2 * H;
  const std::vector<uint32_t> got = host::color_on_depth_pixels(scene, 0);
  ASSERT_EQ(got.size(), size_t(W) * size_t(H));
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x)
      ASSERT_EQ(got[size_t(y) * W + size_t(x)], pack(small.at<cv::Vec3b>(y, x))) << x << " " << y;

  // Registered (same size, same K): packed directly.
  scene.frames[0].K = scene.frames[0].K_depth;
  scene.frames[0].color_path = dir / "small.png";
  scene.width = W;
  scene.height = H;
  const std::vector<uint32_t> same = host::color_on_depth_pixels(scene, 0);
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) ASSERT_EQ(same[size_t(y) * W + size_t(x)], pack(small.at<cv::Vec3b>(y, x)));

  // A missing colour image names its file.
  scene.frames[0].color_path = dir / "missing.png";
  try {
    host::color_on_depth_pixels(scene, 0);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.png"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace uniplane
