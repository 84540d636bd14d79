#include "engine/ops/positional_encoding.h"

#include <cmath>
#include <numbers>
#include <string>

#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

void sine_encoding_3d(vk::Recorder& rec, const Tensor& points, const SineEncoding3dOptions& options,
                      const Tensor& out) {
  const std::string op = "sine_encoding_3d";
  require(points.defined() && out.defined(), op, "points and out must be defined");
  require_dtype(points, DType::f32, op);
  require_dtype(out, DType::f32, op);
  require(points.rank() == 2 && points.dim(1) == 3, op,
          "points '" + points.name() + "' is " + shape_string(points.shape()) + ", expected (N, 3)");
  require(out.rank() == 2 && out.dim(0) == points.dim(0), op,
          "out '" + out.name() + "' is " + shape_string(out.shape()) + ", expected (" +
              std::to_string(points.dim(0)) + ", C)");
  const int64_t c = out.dim(1);
  require(c > 0 && c % 6 == 0, op, "C = " + std::to_string(c) + " must be a positive multiple of 6");
  require(options.channels == 0 || options.channels == c, op,
          "options.channels = " + std::to_string(options.channels) + " but out has " + std::to_string(c));
  for (int a = 0; a < 3; ++a)
    require(std::isfinite(options.extent[size_t(a)]) && options.extent[size_t(a)] > 0 &&
                std::isfinite(options.origin[size_t(a)]),
            op, "extent must be positive and origin finite on every axis (axis " + std::to_string(a) + ")");
  require(std::isfinite(options.temperature) && options.temperature > 0, op, "temperature must be positive");
  require(uint64_t(out.numel()) < (uint64_t(1) << 31), op, "2^31 or more elements are not supported");
  vk::Context& ctx = out.context();
  require(
      uint64_t(out.numel()) <= ctx.caps().max_texel_buffer_elements, op,
      shape_string(out.shape()) + " is more than device '" + ctx.caps().name + "' holds in one texel buffer");
  if (out.numel() == 0) return;
  const float two_pi = float(2.0 * std::numbers::pi);
  const struct {
    uint32_t count, channels, per_axis;
    float log2_temperature, ox, oy, oz, sx, sy, sz;
  } push{uint32_t(out.numel()),
         uint32_t(c),
         uint32_t(c / 3),
         float(std::log2(double(options.temperature))),
         options.origin[0],
         options.origin[1],
         options.origin[2],
         two_pi / options.extent[0],
         two_pi / options.extent[1],
         two_pi / options.extent[2]};
  const double n = double(out.numel());
  rec.dispatch(ctx.pipelines().get("positional_encoding/sine_3d", vk::SpecConstants().set(0, kLocal1D)),
               {points.arg(VK_FORMAT_R32_SFLOAT), out.arg(VK_FORMAT_R32_SFLOAT)}, push, grid_1d(uint64_t(n)),
               {op, shape_string(out.shape()), 8.0 * n, 4.0 * n + 12.0 * double(points.dim(0))});
}

}  // namespace uniplane::ops
