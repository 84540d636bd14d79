// The sine positional encoding of 3D points (engine/ops/positional_encoding.h) against the double
// reference for N in {1, 37, 301} and C in {6, 66, 96}, points inside and somewhat outside the box, an
// anisotropic box and a non-default temperature; tolerance 2e-5 absolute (the arguments are at most a
// few times 2 pi, where float sin / cos and the float normalisation are good to a few 1e-6). Also the
// channel layout spelled out for one point, the allocating nn helper, and bad options.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <numbers>
#include <vector>

#include "engine/nn/positional_encoding.h"
#include "engine/nn/rng.h"
#include "tests/reference/compare.h"
#include "tests/reference/positional_encoding.h"
#include "tests/support/random_vectors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::random_floats;
using test::widen;

class PositionalEncoding : public test::VkTest {};

TEST_F(PositionalEncoding, MatchesReference) {
  nn::Rng rng(31);
  ops::SineEncoding3dOptions o;
  o.origin = {-1.5f, 0.25f, 2.0f};
  o.extent = {3.84f, 2.0f, 0.96f};
  for (const float temperature : {10000.0f, 20.0f}) {
    o.temperature = temperature;
    for (const int64_t n : {1, 37, 301}) {
      for (const int64_t c : {6, 66, 96}) {
        SCOPED_TRACE("N " + std::to_string(n) + " C " + std::to_string(c) + " T " +
                     std::to_string(temperature));
        // Up to 25% of the box beyond either side.
        std::vector<float> pv(size_t(n * 3));
        for (int64_t i = 0; i < n; ++i)
          for (size_t a = 0; a < 3; ++a)
            pv[size_t(i * 3) + a] = o.origin[a] + o.extent[a] * float(rng.uniform(-0.25, 1.25));
        const Tensor points = Tensor::from(ctx(), {n, 3}, pv, "points");
        const Tensor out = Tensor::empty(ctx(), {n, c});
        vk::Recorder rec(ctx());
        ops::sine_encoding_3d(rec, points, o, out);
        rec.submit_and_wait();
        const auto want = ref::sine_encoding_3d(widen(pv), c, {o.origin[0], o.origin[1], o.origin[2]},
                                                {o.extent[0], o.extent[1], o.extent[2]}, temperature);
        EXPECT_TRUE(ref::all_close(out.download<float>(), want, 2e-5, 0));
      }
    }
  }
}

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
