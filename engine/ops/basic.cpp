#include "engine/ops/basic.h"

#include <cstring>

#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {
const vk::Pipeline& pipeline(vk::Context& ctx, const char* shader) {
  return ctx.pipelines().get(shader, vk::SpecConstants().set(0, kLocal1D));
}
void require_words(const Tensor& t, const char* op) {
  require(
      dtype_size(t.dtype()) == 4, op,
      "tensor '" + t.name() + "' is " + dtype_name(t.dtype()) + "; only 32-bit element types are supported");
}
}  // namespace

void fill_bits(vk::Recorder& rec, const Tensor& y, uint32_t bits) {
  require_words(y, "fill");
  if (checked_u32(y.numel(), "fill", "element count") == 0) return;
  // vkCmdFillBuffer: a memset on CPU devices, 10-20x the shader's store rate there.
  rec.fill(y.arg(), bits, shape_string(y.shape()));
}

void fill(vk::Recorder& rec, const Tensor& y, float value) {
  uint32_t bits;
  if (y.dtype() == DType::f32) {
    std::memcpy(&bits, &value, 4);
  } else if (y.dtype() == DType::i32) {
    const int32_t v = int32_t(value);
    std::memcpy(&bits, &v, 4);
  } else {
    bits = uint32_t(value);
  }
  fill_bits(rec, y, bits);
}

void copy(vk::Recorder& rec, const Tensor& x, const Tensor& y, int64_t n, int64_t src_offset,
          int64_t dst_offset) {
  require_words(x, "copy");
  require_words(y, "copy");
  if (n < 0) n = x.numel();
  require(src_offset >= 0 && dst_offset >= 0 && src_offset + n <= x.numel() && dst_offset + n <= y.numel(),
          "copy",
          "range of " + std::to_string(n) + " elements at " + std::to_string(src_offset) + " -> " +
              std::to_string(dst_offset) + " is outside '" + x.name() + "' (" + shape_string(x.shape()) +
              ") or '" + y.name() + "' (" + shape_string(y.shape()) + ")");
  if (n == 0) return;
  struct {
    uint32_t n, src, dst;
  } push{uint32_t(n), uint32_t(src_offset), uint32_t(dst_offset)};
  rec.dispatch(pipeline(x.context(), "basic/copy"), {x.arg(), y.arg()}, push, grid_1d(push.n),
               {"copy", std::to_string(n), 0, 8.0 * double(n)});
}

}  // namespace uniplane::ops
