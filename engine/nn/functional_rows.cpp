#include "engine/nn/functional_rows.h"

#include <string>

#include "engine/nn/tape_grads.h"
#include "engine/ops/basic.h"
#include "engine/ops/concat.h"
#include "engine/ops/gemm.h"
#include "engine/ops/row_gather.h"
#include "engine/ops/sparse_voxels.h"
#include "engine/util/error.h"

namespace uniplane::nn {

namespace {

void require_f32(const Tensor& t, const char* op, const char* what) {
  if (!t.defined()) throw Error(std::string(op) + ": " + what + " is undefined");
  if (t.dtype() != DType::f32)
    throw Error(std::string(op) + ": " + what + " '" + t.name() + "' is " + dtype_name(t.dtype()) +
                ", expected f32");
}

ops::GemmOptions nt_options() {
  ops::GemmOptions o;
  o.trans_b = true;
  return o;
}

}  // namespace

Tensor gather_rows(vk::Recorder& rec, Tape* tape, const Tensor& src, const Tensor& rows) {
  const char* op = "nn::gather_rows";
  require_f32(src, op, "src");
  if (!rows.defined() || rows.dtype() != DType::i32 || rows.rank() != 1)
    throw Error(std::string(op) + ": rows must be an (R) i32 tensor");
  if (src.rank() != 2)
    throw Error(std::string(op) + ": src '" + src.name() + "' is " + shape_string(src.shape()) +
                ", expected (N, C)");
  if (rows.dim(0) > src.dim(0))
    throw Error(std::string(op) + ": " + std::to_string(rows.dim(0)) + " rows cannot be distinct rows of '" +
                src.name() + "' " + shape_string(src.shape()));
  const Tensor y = ops::gather_rows(rec, src, rows);
  if (!tape || !tape->requires_grad(src)) return y;
  tape->record("gather_rows", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "gather_rows");
    ops::gather_rows_backward(r, dy, rows, target_of(r, t, src));
  });
  return y;
}

Tensor concat_rows(vk::Recorder& rec, Tape* tape, const Tensor& a, const Tensor& b) {
  const char* op = "nn::concat_rows";
  require_f32(a, op, "a");
  require_f32(b, op, "b");
  if (a.rank() < 1 || b.rank() != a.rank())
    throw Error(std::string(op) + ": a " + shape_string(a.shape()) + " and b " + shape_string(b.shape()) +
                " must be row sets of one rank");
  Shape shape = a.shape();
  shape[0] = a.dim(0) + b.dim(0);
  const Tensor y = Tensor::empty(a.context(), shape, DType::f32, a.name() + ";" + b.name());
  ops::concat_rows(rec, a, b, y);  // checks the trailing dimensions
  if (!tape) return y;
  const bool wa = tape->requires_grad(a), wb = tape->requires_grad(b);
  if (!wa && !wb) return y;
  tape->record("concat_rows", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "concat_rows");
    // Targets taken in order: for a == b the second one accumulates onto the first.
    const ops::GradOut ga = wa ? target_of(r, t, a) : ops::GradOut{};
    const ops::GradOut gb = wb ? target_of(r, t, b) : ops::GradOut{};
    ops::concat_rows_backward(r, dy, ga, gb);
  });
  return y;
}

Tensor matmul_nt(vk::Recorder& rec, Tape* tape, const Tensor& a, const Tensor& b) {
  const char* op = "nn::matmul_nt";
  require_f32(a, op, "a");
  require_f32(b, op, "b");
  if (a.rank() != 2 || b.rank() != 2 || a.dim(1) != b.dim(1))
    throw Error(std::string(op) + ": a '" + a.name() + "' " + shape_string(a.shape()) + " and b '" +
                b.name() + "' " + shape_string(b.shape()) + " must be (M, K) and (N, K)");
  const int64_t m = a.dim(0), n = b.dim(0), k = a.dim(1);
  const Tensor y = Tensor::empty(a.context(), {m, n}, DType::f32, a.name() + "*" + b.name() + "^T");
  const bool empty = m == 0 || n == 0 || k == 0;
  if (k == 0)
    ops::fill(rec, y, 0.0f);
  else if (!empty)
    ops::gemm(rec, a, b, y, nt_options());
  if (!tape) return y;
  const bool wa = tape->requires_grad(a), wb = tape->requires_grad(b);
  if (!wa && !wb) return y;
  tape->record("matmul_nt", {y}, [=](vk::Recorder& r, Tape& t) {
    const Tensor dy = upstream(t, y, "matmul_nt");
    if (empty) {  // the gradients are zero (or empty): only make sure they exist
      if (wa) t.grad(r, a);
      if (wb) t.grad(r, b);
      return;
    }
    // Targets taken one at a time: for a == b the second product accumulates onto the first.
    if (wa) {
      const ops::GradOut g = target_of(r, t, a);  // da (M, K) = dy (M, N) b (N, K)
      ops::GemmOptions o;
      o.beta = g.accumulate ? 1.0f : 0.0f;
      ops::gemm(r, dy, b, g.tensor, o);
    }
    if (wb) {
      const ops::GradOut g = target_of(r, t, b);  // db (N, K) = dy^T (N, M) a (M, K)
      ops::GemmOptions o;
      o.trans_a = true;
      o.beta = g.accumulate ? 1.0f : 0.0f;
      ops::gemm(r, dy, a, g.tensor, o);
    }
  });
  return y;
}

}  // namespace uniplane::nn
