#include "engine/ops/concat.h"

#include <algorithm>
#include <string>

#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

struct CopyPush {
  uint32_t rows, width, src_ld, src_col0, dst_ld, dst_col0, accumulate;
};

void require_matrix(const Tensor& t, const char* what, const std::string& op) {
  require(t.defined(), op, std::string(what) + " is undefined");
  require_dtype(t, DType::f32, op);
  require(t.rank() == 2, op,
          std::string(what) + " '" + t.name() + "' is " + shape_string(t.shape()) +
              ", expected (rows, channels)");
}

void copy_columns(vk::Recorder& rec, const Tensor& src, uint32_t src_col0, const Tensor& dst,
                  uint32_t dst_col0, uint32_t width, bool accumulate, const std::string& op) {
  const uint32_t rows = checked_u32(dst.dim(0), op, "rows");
  if (rows == 0 || width == 0) return;
  require(uint64_t(rows) * uint64_t(std::max(src.dim(1), dst.dim(1))) < (uint64_t(1) << 31), op,
          "2^31 or more elements are not supported");
  vk::Context& ctx = dst.context();
  const CopyPush push{
      rows, width, uint32_t(src.dim(1)), src_col0, uint32_t(dst.dim(1)), dst_col0, accumulate ? 1u : 0u};
  rec.dispatch(ctx.pipelines().get("concat/copy_columns", vk::SpecConstants().set(0, kLocal1D)),
               {src.arg(), dst.arg()}, push, grid_1d(uint64_t(rows) * width),
               {op, std::to_string(rows) + "x" + std::to_string(width),
                accumulate ? double(rows) * width : 0.0, 4.0 * double(rows) * width * (accumulate ? 3 : 2)});
}

// dst[dst0 + i] (+)= src[src0 + i] for i < n: copy_columns over both tensors viewed as one row.
void copy_flat(vk::Recorder& rec, const Tensor& src, int64_t src0, const Tensor& dst, int64_t dst0, int64_t n,
               bool accumulate, const std::string& op) {
  if (n == 0) return;
  require(uint64_t(std::max(src.numel(), dst.numel())) < (uint64_t(1) << 31), op,
          "2^31 or more elements are not supported");
  vk::Context& ctx = dst.context();
  const CopyPush push{1,
                      uint32_t(n),
                      uint32_t(src.numel()),
                      uint32_t(src0),
                      uint32_t(dst.numel()),
                      uint32_t(dst0),
                      accumulate ? 1u : 0u};
  rec.dispatch(ctx.pipelines().get("concat/copy_columns", vk::SpecConstants().set(0, kLocal1D)),
               {src.arg(), dst.arg()}, push, grid_1d(uint64_t(n)),
               {op, std::to_string(n), accumulate ? double(n) : 0.0, 4.0 * double(n) * (accumulate ? 3 : 2)});
}

Shape trailing(const Tensor& t) {
  return Shape(t.shape().begin() + 1, t.shape().end());
}

void require_rows(const Tensor& t, const char* what, const std::string& op) {
  require(t.defined(), op, std::string(what) + " is undefined");
  require_dtype(t, DType::f32, op);
  require(t.rank() >= 1, op, std::string(what) + " '" + t.name() + "' is a scalar, expected rows");
}

}  // namespace

void concat_rows(vk::Recorder& rec, const Tensor& a, const Tensor& b, const Tensor& y) {
  const std::string op = "concat_rows";
  require_rows(a, "a", op);
  require_rows(b, "b", op);
  require_rows(y, "y", op);
  require(trailing(a) == trailing(b) && trailing(y) == trailing(a) && y.dim(0) == a.dim(0) + b.dim(0), op,
          "y " + shape_string(y.shape()) + " must be (Ra + Rb, ...) for a " + shape_string(a.shape()) +
              " and b " + shape_string(b.shape()) + " with equal trailing dimensions");
  copy_flat(rec, a, 0, y, 0, a.numel(), false, op);
  copy_flat(rec, b, 0, y, a.numel(), b.numel(), false, op);
}

void concat_rows_backward(vk::Recorder& rec, const Tensor& dy, const GradOut& da, const GradOut& db) {
  const std::string op = "concat_rows_backward";
  require_rows(dy, "dy", op);
  require(da.tensor.defined() || db.tensor.defined(), op, "neither gradient is wanted");
  if (da.tensor.defined()) require_rows(da.tensor, "da", op);
  if (db.tensor.defined()) require_rows(db.tensor, "db", op);
  const Tensor& known = da.tensor.defined() ? da.tensor : db.tensor;
  require(trailing(known) == trailing(dy), op,
          "dy " + shape_string(dy.shape()) + " and the gradient '" + known.name() + "' " +
              shape_string(known.shape()) + " must have equal trailing dimensions");
  const int64_t row = shape_numel(trailing(dy));
  // Without da, its rows are dy's minus db's.
  const int64_t ra = da.tensor.defined() ? da.tensor.dim(0) : dy.dim(0) - db.tensor.dim(0);
  require(ra >= 0 && ra <= dy.dim(0) && (!db.tensor.defined() || ra + db.tensor.dim(0) == dy.dim(0)), op,
          "dy " + shape_string(dy.shape()) + " must be (Ra + Rb, ...) for da " +
              (da.tensor.defined() ? shape_string(da.tensor.shape()) : std::string("(not wanted)")) +
              " and db " +
              (db.tensor.defined() ? shape_string(db.tensor.shape()) : std::string("(not wanted)")));
  if (da.tensor.defined()) copy_flat(rec, dy, 0, da.tensor, 0, da.tensor.numel(), da.accumulate, op);
  if (db.tensor.defined()) copy_flat(rec, dy, ra * row, db.tensor, 0, db.tensor.numel(), db.accumulate, op);
}

void concat_columns(vk::Recorder& rec, const Tensor& a, const Tensor& b, const Tensor& y) {
  const std::string op = "concat_columns";
  require_matrix(a, "a", op);
  require_matrix(b, "b", op);
  require_matrix(y, "y", op);
  require(a.dim(0) == y.dim(0) && b.dim(0) == y.dim(0) && a.dim(1) + b.dim(1) == y.dim(1), op,
          "y " + shape_string(y.shape()) + " must be (rows, C1 + C2) for a " + shape_string(a.shape()) +
              " and b " + shape_string(b.shape()));
  const uint32_t c1 = checked_u32(a.dim(1), op, "C1"), c2 = checked_u32(b.dim(1), op, "C2");
  copy_columns(rec, a, 0, y, 0, c1, false, op);
  copy_columns(rec, b, 0, y, c1, c2, false, op);
}

void concat_columns_backward(vk::Recorder& rec, const Tensor& dy, const GradOut& da, const GradOut& db) {
  const std::string op = "concat_columns_backward";
  require_matrix(dy, "dy", op);
  const int64_t c1 = da.tensor.defined() ? da.tensor.dim(1) : -1,
                c2 = db.tensor.defined() ? db.tensor.dim(1) : -1;
  require(da.tensor.defined() && db.tensor.defined(), op,
          "both gradient tensors must be given (they fix the split)");
  require_matrix(da.tensor, "da", op);
  require_matrix(db.tensor, "db", op);
  require(da.tensor.dim(0) == dy.dim(0) && db.tensor.dim(0) == dy.dim(0) && c1 + c2 == dy.dim(1), op,
          "dy " + shape_string(dy.shape()) + " must be (rows, C1 + C2) for da " +
              shape_string(da.tensor.shape()) + " and db " + shape_string(db.tensor.shape()));
  copy_columns(rec, dy, 0, da.tensor, 0, uint32_t(c1), da.accumulate, op);
  copy_columns(rec, dy, uint32_t(c1), db.tensor, 0, uint32_t(c2), db.accumulate, op);
}

}  // namespace uniplane::ops
