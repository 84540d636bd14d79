#include "engine/ops/sparse_conv.h"

#include <algorithm>

#include "engine/ops/basic.h"
#include "engine/ops/linear.h"
#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr uint32_t kLanes = 8;      // the rotation kernel's subgroup size and packing interleave
constexpr uint32_t kRotateWG = 32;  // 4 subgroups
constexpr uint32_t kRotateTM =
    2;  // 8-row groups per subgroup: 16 output rows (measured 1.2-2x over 8 rows x 32)
constexpr uint32_t kRotateC8 = 2;    // 8-column groups per workgroup column: 16 output channels
constexpr uint32_t kWideC8 = 4;      // ... 32 where Cout is a multiple of 32
constexpr uint32_t kRotateKU = 8;    // channel unroll
constexpr uint32_t kGradRows = 512;  // rows per weight-gradient chunk: fixed, so the summation order is
constexpr uint32_t kGradWG = 32;     // weight-gradient tiles per workgroup
// The CPU weight gradient's GEMM over gathered pairs: rows per chunk (a segment's pair capacity, long
// enough that a tile's prologue and stores weigh little), pair unroll (the lists are padded to it),
// invocations per workgroup (4 subgroups, 4 tiles) and the floats of the gathered-operand scratch (kept
// well under the allocator's dedicated-block size, so it is suballocated from reused blocks instead of
// paying the first touch of fresh memory on every call, and small enough to stay in cache between the
// pack and the GEMM).
constexpr uint32_t kGemmRows = 2048;
constexpr uint32_t kGemmKU = 16;
constexpr uint32_t kGemmWG = 32;
constexpr uint64_t kGemmScratchFloats = uint64_t(4) << 20;
constexpr uint32_t kPackUnroll = 2;  // groups of 4 pairs per pack loop iteration
static_assert(kGemmKU % (4 * kPackUnroll) == 0, "the pair lists are padded to the pack's unroll");

struct GatherPush {
  uint32_t n_out, cin, cout, kvol, cp4_or_groups, act, has_bias, accumulate;
};
struct PackPush {
  uint32_t total, cin, cout, cp, kc4;
};
struct GradPush {
  uint32_t n_out, cin, cout, kvol, ctiles, otiles;
};

uint32_t round_up(uint32_t v, uint32_t m) {
  return (v + m - 1) / m * m;
}

std::string shape_of(const Tensor& t) {
  return "'" + t.name() + "' (" + shape_string(t.shape()) + ")";
}

void require_tensor(const Tensor& t, int rank, DType dtype, const char* what, const std::string& op) {
  require(t.defined(), op, std::string(what) + " is undefined");
  require_dtype(t, dtype, op);
  require(t.rank() == rank, op,
          std::string(what) + " " + shape_of(t) + " must have rank " + std::to_string(rank));
}

bool rotate_supported(const vk::DeviceCaps& caps) {
  if (!caps.subgroup_basic || !caps.subgroup_shuffle || !caps.subgroup_vote ||
      caps.max_workgroup_invocations < kRotateWG)
    return false;
  if (caps.subgroup_size_control) return caps.min_subgroup_size <= kLanes && kLanes <= caps.max_subgroup_size;
  return caps.subgroup_size == kLanes;
}

bool use_rotate(vk::Context& ctx) {
  return ctx.cpu_kernels() && rotate_supported(ctx.caps());
}

void require_loops(vk::Context& ctx, uint64_t iterations, const std::string& op, const std::string& what) {
  const uint64_t limit = loop_iteration_limit(ctx.caps());
  require(iterations + 64 <= limit, op,
          what + " needs " + std::to_string(iterations) +
              " loop iterations per invocation, more than device '" + ctx.caps().name + "' runs (" +
              std::to_string(limit) + ")");
}

void require_texels(vk::Context& ctx, uint64_t elements, const std::string& op, const Tensor& t) {
  require(elements <= ctx.caps().max_texel_buffer_elements, op,
          "tensor " + shape_of(t) + " exceeds the device's texel buffer size (" +
              std::to_string(ctx.caps().max_texel_buffer_elements) + " elements)");
}

// The shared output-stationary kernel: y (+)= act(sum_k x[map[k, i]] B[k] + bias), B = W or (transpose)
// W[k]^T; cin / cout are B's.
void gather_conv(vk::Recorder& rec, const Tensor& x, const Tensor& weight, bool transpose, const Tensor& bias,
                 const Tensor& map, Activation act, const Tensor& y, bool accumulate, const std::string& op) {
  vk::Context& ctx = y.context();
  const uint32_t kvol = checked_u32(weight.dim(0), op, "K");
  const uint32_t cin = checked_u32(x.dim(1), op, "Cin"), cout = checked_u32(y.dim(1), op, "Cout");
  const uint32_t n_out = checked_u32(y.dim(0), op, "output rows");
  const uint32_t n_in = checked_u32(x.dim(0), op, "input rows");
  require(uint64_t(n_in) * cin < (uint64_t(1) << 31) && uint64_t(n_out) * cout < (uint64_t(1) << 31) &&
              uint64_t(kvol) * n_out < (uint64_t(1) << 31),
          op, "2^31 or more elements are not supported");
  require(cin >= 1 && cout >= 1, op, "Cin and Cout must be at least 1");
  if (n_out == 0) return;
  const double pairs_bound = double(kvol) * n_out;  // upper bound of the gathered rows
  vk::OpStats stats{op,
                    std::to_string(n_in) + "->" + std::to_string(n_out) + " K" + std::to_string(kvol) + " " +
                        std::to_string(cin) + "->" + std::to_string(cout),
                    2.0 * pairs_bound * cin * cout,
                    4.0 * (pairs_bound * (1 + cin) + double(n_out) * cout * (accumulate ? 2 : 1) +
                           double(kvol) * cin * cout)};
  const Tensor& unused_bias = x;  // any read-only buffer (never the output) when there is no bias
  if (!use_rotate(ctx)) {
    const uint32_t groups = div_up(cout, 4);
    require(uint64_t(n_out) * groups < (uint64_t(1) << 32), op, "too many output rows");
    require_loops(ctx, uint64_t(kvol) * (cin + 1) + 4, op, "K * Cin = " + std::to_string(kvol * cin));
    const GatherPush push{
        n_out, cin, cout, kvol, groups, uint32_t(act), bias.defined() ? 1u : 0u, accumulate ? 1u : 0u};
    const vk::Pipeline& pl = ctx.pipelines().get("sparse_conv/gather_simple",
                                                 vk::SpecConstants().set(0, kLocal1D).set_bool(1, transpose));
    rec.dispatch(pl, {map.arg(), x.arg(), weight.arg(), (bias.defined() ? bias : unused_bias).arg(), y.arg()},
                 push, grid_1d(uint64_t(n_out) * groups), std::move(stats));
    return;
  }
  // 16 x 16 tiles; a Cout of 17-24 (three 8-column groups) takes 8 x 24 tiles instead: one column block
  // without 8 padded columns, and the rows gathered once instead of twice, at the same 24 accumulators.
  // A Cout that is a multiple of 32 takes 16 x 32 tiles, accumulator-major (64 accumulators: the rows
  // gathered half as often; 7-8% faster at 32 -> 32, 53k voxels).
  const uint32_t groups = div_up(cout, kLanes);
  const bool three = groups == 3, wide = groups % kWideC8 == 0;
  const uint32_t tm = three ? 1 : kRotateTM;
  const uint32_t c8 = three ? 3 : wide ? kWideC8 : std::min<uint32_t>(kRotateC8, groups);
  const uint32_t col_blocks = div_up(cout, kLanes * c8);
  const uint32_t cp = round_up(std::max<uint32_t>(cin, 1), kRotateKU), cp4 = cp / 4, kc4 = kvol * cp4;
  const uint64_t packed_floats = uint64_t(col_blocks) * c8 * kc4 * 32;
  require(packed_floats / 4 <= ctx.caps().max_texel_buffer_elements && packed_floats < (uint64_t(1) << 32),
          op,
          "the packed weight (" + std::to_string(packed_floats) +
              " floats) exceeds the device's texel buffer size");
  require_loops(ctx, uint64_t(kvol) * (1 + cp4 / (kRotateKU / 4)), op,
                "K = " + std::to_string(kvol) + " at Cin = " + std::to_string(cin));
  // Feature texels of 4, 2 or 1 floats: the widest that whole rows of x line up with (fewer fetches).
  const uint32_t fw = cin % 4 == 0 && x.offset() % 16 == 0 ? 4 : cin % 2 == 0 && x.offset() % 8 == 0 ? 2 : 1;
  require_texels(ctx, uint64_t(n_in) * cin / fw, op, x);
  require_texels(ctx, uint64_t(kvol) * n_out, op, map);
  require_texels(ctx, uint64_t(weight.numel()), op, weight);

  Tensor packed = Tensor::empty(ctx, {int64_t(packed_floats)}, DType::f32, "sparse_conv.w_packed");
  const PackPush pack{uint32_t(packed_floats), cin, cout, cp, kc4};
  rec.dispatch(
      ctx.pipelines().get("sparse_conv/pack_weights",
                          vk::SpecConstants().set(0, kLocal1D).set_bool(1, transpose)),
      {weight.arg(VK_FORMAT_R32_SFLOAT), packed.arg(VK_FORMAT_R32G32B32A32_SFLOAT)}, pack,
      grid_1d(packed_floats / 4),
      {"sparse_conv_pack", std::to_string(kvol) + "x" + std::to_string(cin) + "x" + std::to_string(cout), 0,
       4.0 * (double(weight.numel()) + double(packed_floats))});

  vk::PipelineRequest req{fw == 4   ? "sparse_conv/gather_rotate_vec4"
                          : fw == 2 ? "sparse_conv/gather_rotate_vec2"
                                    : "sparse_conv/gather_rotate_scalar",
                          vk::SpecConstants()
                              .set(0, kRotateWG)
                              .set(1, tm)
                              .set(2, c8)
                              .set(3, kRotateKU)
                              .set(4, uint32_t(act))
                              .set_bool(5, accumulate)
                              .set_bool(6, tm * c8 * kLanes > 32)};
  if (ctx.caps().subgroup_size_control) {
    req.required_subgroup_size = kLanes;
    req.full_subgroups = true;
  }
  const GatherPush push{
      n_out, cin, cout, kvol, cp4, uint32_t(act), bias.defined() ? 1u : 0u, accumulate ? 1u : 0u};
  const uint32_t row_blocks = div_up(n_out, kLanes * tm), subgroups = kRotateWG / kLanes;
  rec.dispatch(ctx.pipelines().get(req),
               {map.arg(),
                x.arg(fw == 4   ? VK_FORMAT_R32G32B32A32_SFLOAT
                      : fw == 2 ? VK_FORMAT_R32G32_SFLOAT
                                : VK_FORMAT_R32_SFLOAT),
                packed.arg(VK_FORMAT_R32G32B32A32_SFLOAT),
                (bias.defined() ? bias : packed).arg(VK_FORMAT_R32_SFLOAT), y.arg()},
               push, {col_blocks, div_up(row_blocks, subgroups), 1}, std::move(stats));
}

void require_map(const Tensor& map, int64_t kvol, int64_t rows, const char* what, const std::string& op) {
  require_tensor(map, 2, DType::i32, what, op);
  require(map.dim(0) == kvol && map.dim(1) == rows, op,
          std::string(what) + " " + shape_of(map) + " must be " + std::to_string(kvol) + "x" +
              std::to_string(rows) + " (kernel offsets x rows)");
}

}  // namespace

std::string sparse_conv_kernel_name(vk::Context& ctx) {
  if (!use_rotate(ctx)) return "simple (1 row x 4 channels per invocation)";
  return "rotate " + std::to_string(8 * kRotateTM) + " rows x " + std::to_string(8 * kRotateC8) +
         " channels per subgroup (16 x 32 where Cout is a multiple of 32, 8 x 24 for 17-24), ku" +
         std::to_string(kRotateKU);
}

void sparse_conv_forward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Tensor& bias,
                         const Tensor& nbr, Activation act, const Tensor& y, bool accumulate) {
  const std::string op = "sparse_conv_forward";
  require_tensor(x, 2, DType::f32, "x", op);
  require_tensor(weight, 3, DType::f32, "weight", op);
  require_tensor(y, 2, DType::f32, "y", op);
  require(weight.dim(1) == x.dim(1) && weight.dim(2) == y.dim(1), op,
          "weight " + shape_of(weight) + " (K x Cin x Cout) does not fit x " + shape_of(x) + " and y " +
              shape_of(y));
  require_map(nbr, weight.dim(0), y.dim(0), "nbr", op);
  if (bias.defined()) {
    require_dtype(bias, DType::f32, op);
    require(bias.numel() == y.dim(1), op, "bias " + shape_of(bias) + " must have Cout values");
  }
  require(!accumulate || act == Activation::none, op, "accumulating into y needs activation none");
  gather_conv(rec, x, weight, false, bias, nbr, act, y, accumulate, op);
}

void sparse_conv_input_grad(vk::Recorder& rec, const Tensor& dz, const Tensor& weight, const Tensor& nbr_t,
                            const GradOut& dx) {
  const std::string op = "sparse_conv_input_grad";
  require_tensor(dz, 2, DType::f32, "dz", op);
  require_tensor(weight, 3, DType::f32, "weight", op);
  require_tensor(dx.tensor, 2, DType::f32, "dx", op);
  require(weight.dim(2) == dz.dim(1) && weight.dim(1) == dx.tensor.dim(1), op,
          "weight " + shape_of(weight) + " (K x Cin x Cout) does not fit dz " + shape_of(dz) + " and dx " +
              shape_of(dx.tensor));
  require_map(nbr_t, weight.dim(0), dx.tensor.dim(0), "nbr_t", op);
  gather_conv(rec, dz, weight, true, Tensor(), nbr_t, Activation::none, dx.tensor, dx.accumulate, op);
}

void sparse_conv_weight_grad(vk::Recorder& rec, const Tensor& x, const Tensor& dz, const Tensor& nbr,
                             const GradOut& dweight) {
  const std::string op = "sparse_conv_weight_grad";
  require_tensor(x, 2, DType::f32, "x", op);
  require_tensor(dz, 2, DType::f32, "dz", op);
  const Tensor& dw = dweight.tensor;
  require_tensor(dw, 3, DType::f32, "dweight", op);
  require(dw.dim(1) == x.dim(1) && dw.dim(2) == dz.dim(1), op,
          "dweight " + shape_of(dw) + " (K x Cin x Cout) does not fit x " + shape_of(x) + " and dz " +
              shape_of(dz));
  require_map(nbr, dw.dim(0), dz.dim(0), "nbr", op);
  vk::Context& ctx = dw.context();
  const uint32_t kvol = checked_u32(dw.dim(0), op, "K"), cin = checked_u32(x.dim(1), op, "Cin");
  const uint32_t cout = checked_u32(dz.dim(1), op, "Cout"), n_out = checked_u32(dz.dim(0), op, "rows");
  const uint32_t n_in = checked_u32(x.dim(0), op, "input rows");
  if (dw.numel() == 0) return;
  if (n_out == 0) {  // no rows: the gradient is zero
    if (!dweight.accumulate) fill(rec, dw, 0.0f);
    return;
  }
  const bool vec4 = cin % 4 == 0 && cout % 4 == 0 && x.offset() % 16 == 0 && dz.offset() % 16 == 0;
  const bool gemm = use_rotate(ctx);
  const uint32_t chunks = div_up(n_out, gemm ? kGemmRows : kGradRows);
  require(chunks <= ctx.caps().max_workgroup_count[1] && kvol <= ctx.caps().max_workgroup_count[2], op,
          "too many rows or kernel offsets for the device's grid");
  const uint64_t cols = uint64_t(kvol) * cin * cout;
  require(uint64_t(chunks) * cols < (uint64_t(1) << 31), op, "the partial sums exceed 2^31 elements");
  // Texel widths of the rows of x and dz: on CPU devices the widest whole rows line up with, on GPUs
  // rgba32f where both are multiples of 4 (weight_grad_vec4), else r32f.
  const auto width = [&](uint32_t c, const Tensor& t) -> uint32_t {
    if (!gemm) return vec4 ? 4 : 1;
    return c % 4 == 0 && t.offset() % 16 == 0 ? 4 : c % 2 == 0 && t.offset() % 8 == 0 ? 2 : 1;
  };
  const uint32_t xw = width(cin, x), dw_w = width(cout, dz);
  require_texels(ctx, uint64_t(n_in) * cin / xw, op, x);
  require_texels(ctx, uint64_t(n_out) * cout / dw_w, op, dz);
  require_texels(ctx, uint64_t(kvol) * n_out, op, nbr);
  Tensor partials = Tensor::empty(ctx, {int64_t(chunks), int64_t(cols)}, DType::f32, "dW.partials");
  const VkFormat fmt = vec4 ? VK_FORMAT_R32G32B32A32_SFLOAT : VK_FORMAT_R32_SFLOAT;
  const double pairs_bound = double(kvol) * n_out;
  vk::OpStats stats{op,
                    std::to_string(n_out) + " K" + std::to_string(kvol) + " " + std::to_string(cin) + "x" +
                        std::to_string(cout),
                    2.0 * pairs_bound * cin * cout,
                    4.0 * (pairs_bound * (1 + cin + cout) + double(chunks) * double(cols))};
  if (gemm) {
    // Per segment (offset, chunk of rows): the pair list, its x and dz rows gathered and transposed into
    // the rotation GEMM's operand layout, then 16 x 16 tiles of x_seg^T dz_seg. The gathered operands
    // live in one scratch buffer reused batch after batch (a bounded footprint at any voxel count).
    const uint64_t segments = uint64_t(kvol) * chunks;
    const uint32_t cin_p = round_up(cin, 16), cout_p = round_up(cout, 16);
    const uint64_t seg_floats = uint64_t(cin_p + cout_p) * kGemmRows;
    const uint64_t budget =
        std::min<uint64_t>(kGemmScratchFloats, uint64_t(ctx.caps().max_texel_buffer_elements) * 4);
    const uint64_t per_batch = std::min<uint64_t>(
        {segments, std::max<uint64_t>(1, budget / seg_floats), ctx.caps().max_workgroup_count[1]});
    require(seg_floats * per_batch / 4 <= ctx.caps().max_texel_buffer_elements &&
                segments * kGemmRows * 2 < (uint64_t(1) << 31) &&
                segments * kGemmRows / 2 <= ctx.caps().max_texel_buffer_elements &&
                seg_floats * per_batch < (uint64_t(1) << 32),
            op, "the pair lists exceed the device's buffer limits");
    Tensor pairs = Tensor::empty(ctx, {int64_t(segments * kGemmRows * 2)}, DType::i32, "dW.pairs");
    Tensor counts = Tensor::empty(ctx, {int64_t(segments)}, DType::u32, "dW.pair_counts");
    Tensor packed = Tensor::empty(ctx, {int64_t(seg_floats * per_batch)}, DType::f32, "dW.gathered");
    struct {
      uint32_t n_out, kvol, chunks;
    } cpush{n_out, kvol, chunks};
    rec.dispatch(ctx.pipelines().get("sparse_conv/compact_pairs",
                                     vk::SpecConstants().set(0, kLanes).set(1, kGemmRows).set(2, kGemmKU)),
                 {nbr.arg(VK_FORMAT_R32_SINT), pairs.arg(), counts.arg()}, cpush, grid_1d(segments, kLanes),
                 {"sparse_conv_compact_pairs", std::to_string(kvol) + "x" + std::to_string(n_out), 0,
                  4.0 * (double(kvol) * n_out * 3)});
    const uint32_t tiles = (cin_p / 16) * (cout_p / 16), subgroups = kGemmWG / kLanes;
    vk::PipelineRequest req{"sparse_conv/weight_grad_gemm",
                            vk::SpecConstants().set(0, kGemmWG).set(1, kGemmRows).set(2, kGemmKU)};
    if (ctx.caps().subgroup_size_control) {
      req.required_subgroup_size = kLanes;
      req.full_subgroups = true;
    }
    const vk::Pipeline& pack_pl = ctx.pipelines().get(
        "sparse_conv/weight_grad_pack",
        vk::SpecConstants().set(0, kLanes).set(1, kGemmRows).set(2, xw).set(3, dw_w).set(4, kPackUnroll));
    const auto texel_format = [](uint32_t w) {
      return w == 4 ? VK_FORMAT_R32G32B32A32_SFLOAT : w == 2 ? VK_FORMAT_R32G32_SFLOAT : VK_FORMAT_R32_SFLOAT;
    };
    const uint32_t x_groups = div_up(cin_p / 4, kLanes), dz_groups = div_up(cout_p / 4, kLanes);
    const vk::Pipeline& gemm_pl = ctx.pipelines().get(req);
    for (uint64_t s0 = 0; s0 < segments; s0 += per_batch) {
      const uint32_t nsegs = uint32_t(std::min<uint64_t>(per_batch, segments - s0));
      struct {
        uint32_t cin, cout, cin_p, cout_p, seg0, nsegs, x_groups;
      } ppush{cin, cout, cin_p, cout_p, uint32_t(s0), nsegs, x_groups};
      const double seg_pairs = double(nsegs) * double(n_out) / double(chunks);  // bound, as stats
      rec.dispatch(pack_pl,
                   {pairs.arg(VK_FORMAT_R32G32B32A32_SINT), counts.arg(), x.arg(texel_format(xw)),
                    dz.arg(texel_format(dw_w)), packed.arg()},
                   ppush, {x_groups + dz_groups, nsegs, 1},
                   {"sparse_conv_weight_grad_pack",
                    std::to_string(nsegs) + " segments " + std::to_string(cin) + "x" + std::to_string(cout),
                    0, 4.0 * seg_pairs * (2.0 * (cin + cout) + 2)});
      struct {
        uint32_t cin, cout, cin_p, cout_p, kvol, chunks, seg0, nsegs;
      } gpush{cin, cout, cin_p, cout_p, kvol, chunks, uint32_t(s0), nsegs};
      vk::OpStats batch_stats{op,
                              std::to_string(n_out) + " K" + std::to_string(kvol) + " " +
                                  std::to_string(cin) + "x" + std::to_string(cout),
                              2.0 * seg_pairs * cin * cout,
                              4.0 * (seg_pairs * (cin + cout) + double(nsegs) * cin * cout)};
      rec.dispatch(gemm_pl, {packed.arg(VK_FORMAT_R32G32B32A32_SFLOAT), counts.arg(), partials.arg()}, gpush,
                   {div_up(tiles, subgroups), nsegs, 1}, std::move(batch_stats));
    }
  } else {  // 4 x 8 tiles of dW[k], one per invocation
    const uint32_t ctiles = div_up(cin, 4), otiles = div_up(cout, 8);
    const GradPush push{n_out, cin, cout, kvol, ctiles, otiles};
    rec.dispatch(ctx.pipelines().get(vec4 ? "sparse_conv/weight_grad_vec4" : "sparse_conv/weight_grad_scalar",
                                     vk::SpecConstants().set(0, kGradWG).set(1, kGradRows)),
                 {nbr.arg(), x.arg(fmt), dz.arg(fmt), partials.arg()}, push,
                 {div_up(uint64_t(ctiles) * otiles, kGradWG), chunks, kvol}, std::move(stats));
  }
  struct {
    uint32_t chunks, cols, accumulate;
  } push2{chunks, uint32_t(cols), dweight.accumulate ? 1u : 0u};
  rec.dispatch(ctx.pipelines().get("linear/column_sum", vk::SpecConstants().set(0, kLocal1D)),
               {partials.arg(), dw.arg()}, push2, grid_1d(cols),
               {"sparse_conv_weight_grad_sum", std::to_string(chunks) + "x" + std::to_string(cols),
                double(chunks) * double(cols), 4.0 * (double(chunks) * double(cols) + 2.0 * double(cols))});
}

void sparse_conv_backward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Tensor& nbr,
                          const Tensor& nbr_t, Activation act, const Tensor& y, const Tensor& dy,
                          const Tensor& dz, const SparseConvGrads& grads) {
  const bool need_dz = act != Activation::none || grads.dbias.tensor.defined();
  if (need_dz) bias_act_backward(rec, act, y, dy, dz, grads.dbias);
  // bias_act_backward leaves the bias gradient alone when there are no rows; it is zero then.
  if (y.dim(0) == 0 && grads.dbias.tensor.defined() && !grads.dbias.accumulate)
    fill(rec, grads.dbias.tensor, 0.0f);
  const Tensor& g = need_dz ? dz : dy;
  if (grads.dweight.tensor.defined()) sparse_conv_weight_grad(rec, x, g, nbr, grads.dweight);
  if (grads.dx.tensor.defined()) sparse_conv_input_grad(rec, g, weight, nbr_t, grads.dx);
}

}  // namespace uniplane::ops
