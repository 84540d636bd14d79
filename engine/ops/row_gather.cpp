#include "engine/ops/row_gather.h"

#include <algorithm>
#include <string>
#include <vector>

#include "engine/ops/basic.h"
#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

void gather_rows_backward(vk::Recorder& rec, const Tensor& dout, const Tensor& rows, const GradOut& dsrc) {
  const std::string op = "gather_rows_backward";
  require(dout.defined() && rows.defined() && dsrc.tensor.defined(), op,
          "dout, rows and dsrc must be defined");
  require_dtype(dout, DType::f32, op);
  require_dtype(rows, DType::i32, op);
  require_dtype(dsrc.tensor, DType::f32, op);
  const Tensor& dst = dsrc.tensor;
  require(dout.rank() == 2 && rows.rank() == 1 && dst.rank() == 2 && dout.dim(0) == rows.dim(0) &&
              dout.dim(1) == dst.dim(1),
          op,
          "dout " + shape_string(dout.shape()) + ", rows " + shape_string(rows.shape()) + " and dsrc " +
              shape_string(dst.shape()) + " must be (M, C), (M) and (N, C)");
  require(rows.dim(0) <= dst.dim(0), op,
          std::to_string(rows.dim(0)) + " rows cannot be distinct rows of a source of " +
              std::to_string(dst.dim(0)));
  require(uint64_t(dst.numel()) < (uint64_t(1) << 31), op, "2^31 or more elements are not supported");
  if (!dsrc.accumulate) fill(rec, dst, 0.0f);
  const int64_t m = rows.dim(0), c = dout.dim(1);
  if (m * c == 0) return;
  vk::Context& ctx = dout.context();
  const std::string shape = std::to_string(m) + "x" + std::to_string(c);
  const double bytes = 12.0 * double(m * c) + 4.0 * double(m);
  // Texels of 4 or 1 floats where every view is texel-aligned and within the texel limit; SSBO floats
  // otherwise.
  const uint64_t align = std::max<uint64_t>(ctx.caps().min_texel_buffer_offset_alignment, 1);
  const uint64_t limit = ctx.caps().max_texel_buffer_elements;
  const bool texel = dout.offset() % align == 0 && rows.offset() % align == 0 && dst.offset() % align == 0 &&
                     uint64_t(dst.numel()) <= limit && uint64_t(m * c) <= limit;
  if (texel) {
    const bool vec4 = c % 4 == 0 && dout.offset() % 16 == 0 && dst.offset() % 16 == 0;
    const int64_t w = vec4 ? 4 : 1;
    const VkFormat f = vec4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
    const struct {
      uint32_t count, cols, dst_rows;
    } tp{uint32_t(m * c / w), uint32_t(c / w), uint32_t(dst.dim(0))};
    rec.dispatch(ctx.pipelines().get(vec4 ? "sparse/scatter_add_rows_vec4" : "sparse/scatter_add_rows_scalar",
                                     vk::SpecConstants().set(0, kLocal1D)),
                 {dout.arg(f), rows.arg(VK_FORMAT_R32_SINT), dst.arg(f)}, tp, grid_1d(uint64_t(m * c / w)),
                 {op, shape, double(m * c), bytes});
    return;
  }
  const struct {
    uint32_t count, channels, dst_rows;
  } push{uint32_t(m * c), uint32_t(c), uint32_t(dst.dim(0))};
  rec.dispatch(ctx.pipelines().get("sparse/scatter_add_rows", vk::SpecConstants().set(0, kLocal1D)),
               {dout.arg(), rows.arg(), dst.arg()}, push, grid_1d(uint64_t(m * c)),
               {op, shape, double(m * c), bytes});
}

void check_distinct_rows(const Tensor& rows, int64_t n) {
  const std::string op = "check_distinct_rows";
  require(rows.defined() && rows.rank() == 1, op, "rows must be an (R) i32 tensor");
  require_dtype(rows, DType::i32, op);
  std::vector<uint8_t> seen(size_t(std::max<int64_t>(n, 0)), 0);
  const std::vector<int32_t> v = rows.download<int32_t>();
  for (size_t i = 0; i < v.size(); ++i) {
    require(v[i] >= 0 && v[i] < n, op,
            "rows[" + std::to_string(i) + "] = " + std::to_string(v[i]) + " is outside [0, " +
                std::to_string(n) + ")");
    require(!seen[size_t(v[i])], op,
            "row " + std::to_string(v[i]) + " appears twice (again at " + std::to_string(i) + ")");
    seen[size_t(v[i])] = 1;
  }
}

}  // namespace uniplane::ops
