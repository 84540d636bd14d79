// The sine positional encoding of 3D points (engine/ops/positional_encoding.h): the channel layout spelled
// out for one point (tolerance 2e-6: arguments below 2 pi), the allocating nn helper, and bad options.
// Against the double reference over sizes, boxes and temperatures it is an op-harness case
// (tests/ops/positional_encoding.cpp).
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "engine/nn/functional_positional_encoding.h"
#include "tests/reference/compare.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

class PositionalEncoding : public test::VkTest {};

// C = 12, F = 4 per axis: [sin(u), cos(u), sin(u / sqrt(T)), cos(u / sqrt(T))] for u = 2 pi (x, y, z).
TEST_F(PositionalEncoding, ChannelLayout) {
  const std::vector<float> pv{0.125f, 0.5f, 0.75f};
  const Tensor points = Tensor::from(ctx(), {1, 3}, pv);
  ops::SineEncoding3dOptions o;
  o.channels = 12;
  vk::Recorder rec(ctx());
  const Tensor out = nn::sine_encoding_3d(rec, points, o);
  rec.submit_and_wait();
  ASSERT_EQ(out.shape(), (Shape{1, 12}));
  std::vector<double> want;
  for (const float p : pv) {
    const double u = 2 * std::numbers::pi * p;
    want.insert(want.end(), {std::sin(u), std::cos(u), std::sin(u / 100.0), std::cos(u / 100.0)});
  }
  EXPECT_TRUE(ref::all_close(out.download<float>(), want, 2e-6, 0));
}

TEST_F(PositionalEncoding, EmptyAndBadOptions) {
  const Tensor points = Tensor::from(ctx(), {2, 3}, std::vector<float>(6, 0.5f));
  ops::SineEncoding3dOptions o;
  vk::Recorder rec(ctx());
  EXPECT_THROW(ops::sine_encoding_3d(rec, points, o, Tensor::empty(ctx(), {2, 9})), Error);  // not 6k
  EXPECT_THROW(ops::sine_encoding_3d(rec, points, o, Tensor::empty(ctx(), {3, 6})), Error);  // rows
  EXPECT_THROW(ops::sine_encoding_3d(rec, points.reshape({3, 2}), o, Tensor::empty(ctx(), {3, 6})), Error);
  EXPECT_THROW(nn::sine_encoding_3d(rec, points, o), Error);  // channels unset
  o.channels = 12;
  EXPECT_THROW(ops::sine_encoding_3d(rec, points, o, Tensor::empty(ctx(), {2, 6})), Error);  // disagrees
  o.extent = {1.0f, 0.0f, 1.0f};
  EXPECT_THROW(nn::sine_encoding_3d(rec, points, o), Error);
  o.extent = {1.0f, 1.0f, 1.0f};
  o.temperature = 0.0f;
  EXPECT_THROW(nn::sine_encoding_3d(rec, points, o), Error);
  o.temperature = 10000.0f;
  const Tensor none = nn::sine_encoding_3d(rec, Tensor::empty(ctx(), {0, 3}), o);
  rec.submit_and_wait();
  EXPECT_EQ(none.shape(), (Shape{0, 12}));
}

}  // namespace
}  // namespace uniplane
