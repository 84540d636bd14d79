#include "engine/ops/attention.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "engine/ops/aliasing.h"
#include "engine/ops/attention_internal.h"
#include "engine/ops/op_util.h"
#include "engine/ops/rows.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace detail = attention_detail;
using detail::kOp;

namespace {

constexpr VkFormat kVec4 = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kVec2 = VK_FORMAT_R32G32_SFLOAT;
constexpr VkFormat kFloat = VK_FORMAT_R32_SFLOAT;
constexpr VkFormat kUint = VK_FORMAT_R32_UINT;

// The automatic chunking aims at this many 8-lane groups per dispatch (enough to fill a GPU; lavapipe's
// cores are busy long before), with chunks of at least kMinChunkKeys so the combine stays small.
constexpr int64_t kTargetGroups = 2048;
constexpr int64_t kMinChunkKeys = 128;
// Queries per lane in the forward: they share every rotated key and value, so each fetch and shuffle
// feeds that many multiply-adds (more live registers, still a net gain on llvmpipe up to head_dim 64).
constexpr int64_t kQueriesPerLane = 2;
// Iterations kept free of the loop limit for the kernels' other loops.
constexpr uint64_t kLoopReserve = 64;

// Matches shaders/attention/push.glsl.
struct FusedPush {
  uint32_t groups, nq, nk, c4, heads, qblocks, words, chunk_keys, chunks;
  float scale;
  uint32_t kblocks;
};

struct CombinePush {
  uint32_t nq, heads, d4, chunks;
};

struct DqCombinePush {
  uint32_t nq, heads, d4, chunks;
  float scale;
};

// A multiple of every subgroup size the device may use (full subgroups need one of maxSubgroupSize).
uint32_t fused_local(const vk::DeviceCaps& caps) {
  return std::max({64u, caps.subgroup_size, caps.max_subgroup_size});
}

// The 8-lane-group kernels' pipeline: local size a multiple of the subgroup size, full subgroups.
const vk::Pipeline& group_pipeline(vk::Context& ctx, const char* shader, vk::SpecConstants spec) {
  vk::PipelineRequest req{shader, spec.set(0, fused_local(ctx.caps()))};
  req.full_subgroups = ctx.caps().subgroup_size_control;
  return ctx.pipelines().get(req);
}

std::array<uint32_t, 3> group_grid(vk::Context& ctx, uint64_t groups) {
  return grid_1d(groups * 8, fused_local(ctx.caps()));
}

bool use_fused(vk::Context& ctx, AttentionKernel kernel, const std::string& what) {
  if (kernel == AttentionKernel::unfused) return false;
  const bool ok = attention_fused_supported(ctx);
  if (kernel == AttentionKernel::fused)
    require(ok, what,
            "the fused kernel needs subgroupShuffle and a subgroup size that is a multiple of 8; device '" +
                ctx.caps().name + "' has neither (use AttentionKernel::unfused)");
  return ok;
}

FusedPush fused_push(const detail::Shape& s, const AttentionChunking& ch, uint64_t groups) {
  const int64_t qblocks = (s.nq + 7) / 8, kblocks = (s.nk + 7) / 8;
  return {uint32_t(groups),    uint32_t(s.nq),    uint32_t(s.nk),    uint32_t(s.c / 4),
          uint32_t(s.heads),   uint32_t(qblocks), uint32_t(s.words), uint32_t(ch.chunk_keys),
          uint32_t(ch.chunks), s.scale,           uint32_t(kblocks)};
}

// Mask and open-row bindings; a dummy u32 tensor where there is no mask (the kernels never read it).
struct MaskArgs {
  Tensor mask, open;
};
MaskArgs mask_args(vk::Recorder& rec, vk::Context& ctx, const Tensor& mask, const detail::Shape& s) {
  if (s.masked) return {mask, detail::open_rows(rec, mask, s)};
  const Tensor dummy = Tensor::empty(ctx, {4}, DType::u32, "attention_no_mask");
  return {dummy, dummy};
}

void fused_forward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& mask,
                   const Tensor& out, const Tensor& lse, const detail::Shape& s, const AttentionOptions& o) {
  vk::Context& ctx = q.context();
  const AttentionChunking ch = attention_chunking(ctx, s.nq, s.nk, o);
  const int64_t d4 = s.d / 4, qblocks = (s.nq + 7) / 8;
  const int64_t qpl = kQueriesPerLane, qgroups = (qblocks + qpl - 1) / qpl;
  const uint64_t groups = uint64_t(qgroups * s.heads * ch.chunks);
  const MaskArgs m = mask_args(rec, ctx, mask, s);
  const Tensor part_ml = Tensor::empty(ctx, {ch.chunks, s.heads, s.nq, 2}, DType::f32, "attention_part_ml");
  const Tensor part_acc =
      Tensor::empty(ctx, {ch.chunks, s.heads, s.nq, s.d}, DType::f32, "attention_part_acc");
  FusedPush push = fused_push(s, ch, groups);
  push.qblocks = uint32_t(qgroups);
  const auto& pipe =
      group_pipeline(ctx, "attention/forward_chunk",
                     vk::SpecConstants().set(1, uint32_t(d4)).set_bool(2, s.masked).set(3, uint32_t(qpl)));
  const double pairs = double(s.nq) * double(s.nk) * double(s.heads);
  // Two products (4 D flops per pair) and the online softmax (about 6 per pair); k and v read once per
  // block of 8 queries.
  rec.dispatch(
      pipe,
      {q.arg(kVec4), k.arg(kVec4), v.arg(kVec4), m.mask.arg(kUint), m.open.arg(kUint), part_ml.arg(),
       part_acc.arg()},
      push, group_grid(ctx, groups),
      {"attention_forward_chunk", s.text() + ", " + std::to_string(ch.chunks) + " chunks",
       pairs * (4.0 * double(s.d) + 6.0),
       8.0 * double(s.nk) * double(s.c) * double(qblocks) + double(part_acc.bytes() + part_ml.bytes())});
  const CombinePush cp{uint32_t(s.nq), uint32_t(s.heads), uint32_t(d4), uint32_t(ch.chunks)};
  const uint64_t quads = uint64_t(s.heads * s.nq * d4);
  rec.dispatch(ctx.pipelines().get("attention/combine", vk::SpecConstants().set(0, kLocal1D)),
               {part_ml.arg(kVec2), part_acc.arg(kVec4), out.arg(), lse.arg()}, cp, grid_1d(quads),
               {"attention_combine", s.text(), double(quads) * double(ch.chunks) * 12.0,
                double(part_acc.bytes() + 2 * part_ml.bytes() + out.bytes() + lse.bytes())});
}

void fused_backward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& mask,
                    const Tensor& out, const Tensor& lse, const Tensor& dout, const AttentionGrads& g,
                    const detail::Shape& s, const AttentionOptions& o) {
  vk::Context& ctx = q.context();
  const int64_t d4 = s.d / 4, qblocks = (s.nq + 7) / 8, kblocks = (s.nk + 7) / 8;
  const MaskArgs m = mask_args(rec, ctx, mask, s);
  const Tensor delta = Tensor::empty(ctx, {s.heads, s.nq}, DType::f32, "attention_delta");
  const struct { uint32_t nq, heads, d4; } dp{uint32_t(s.nq), uint32_t(s.heads), uint32_t(d4)};
  rec.dispatch(ctx.pipelines().get("attention/backward_delta", vk::SpecConstants().set(0, kLocal1D)),
               {out.arg(kVec4), dout.arg(kVec4), delta.arg()}, dp, grid_1d(uint64_t(s.heads * s.nq)),
               {"attention_backward_delta", s.text(), 2.0 * double(s.nq * s.c),
                double(out.bytes() + dout.bytes() + delta.bytes())});
  const double pairs = double(s.nq) * double(s.nk) * double(s.heads);
  const AttentionChunking ch = attention_chunking(ctx, s.nq, s.nk, o);
  if (g.dq.tensor.defined()) {
    const uint64_t groups = uint64_t(qblocks * s.heads * ch.chunks);
    const Tensor part_dq =
        Tensor::empty(ctx, {ch.chunks, s.heads, s.nq, s.d}, DType::f32, "attention_part_dq");
    const FusedPush push = fused_push(s, ch, groups);
    const auto& pipe = group_pipeline(ctx, "attention/backward_dq_chunk",
                                      vk::SpecConstants().set(1, uint32_t(d4)).set_bool(2, s.masked));
    // Scores, dout.v and ds k: 6 D flops per pair, plus exp and ds.
    rec.dispatch(pipe,
                 {q.arg(kVec4), k.arg(kVec4), v.arg(kVec4), m.mask.arg(kUint), m.open.arg(kUint),
                  dout.arg(kVec4), lse.arg(kFloat), delta.arg(kFloat), part_dq.arg()},
                 push, group_grid(ctx, groups),
                 {"attention_backward_dq_chunk", s.text() + ", " + std::to_string(ch.chunks) + " chunks",
                  pairs * (6.0 * double(s.d) + 4.0),
                  12.0 * double(s.nk) * double(s.c) * double(qblocks) + double(part_dq.bytes())});
    const DqCombinePush cp{uint32_t(s.nq), uint32_t(s.heads), uint32_t(d4), uint32_t(ch.chunks), s.scale};
    const uint64_t quads = uint64_t(s.heads * s.nq * d4);
    rec.dispatch(ctx.pipelines().get("attention/backward_dq_combine",
                                     vk::SpecConstants().set(0, kLocal1D).set_bool(1, g.dq.accumulate)),
                 {part_dq.arg(kVec4), g.dq.tensor.arg()}, cp, grid_1d(quads),
                 {"attention_backward_dq_combine", s.text(), double(quads) * double(ch.chunks) * 4.0,
                  double(part_dq.bytes() + g.dq.tensor.bytes() * (g.dq.accumulate ? 2 : 1))});
  }
  const bool want_dk = g.dk.tensor.defined(), want_dv = g.dv.tensor.defined();
  if (!want_dk && !want_dv) return;
  const Tensor dummy = Tensor::empty(ctx, {4}, DType::f32, "attention_unused_grad");
  const uint64_t groups = uint64_t(kblocks * s.heads);
  const FusedPush push = fused_push(s, ch, groups);
  const auto dispatch = [&](bool dk_pass, bool dv_pass) {
    const auto& pipe = group_pipeline(ctx, "attention/backward_dkdv",
                                      vk::SpecConstants()
                                          .set(1, uint32_t(d4))
                                          .set_bool(2, s.masked)
                                          .set_bool(3, dk_pass)
                                          .set_bool(4, dv_pass)
                                          .set_bool(5, g.dk.accumulate)
                                          .set_bool(6, g.dv.accumulate));
    const Tensor& dk = dk_pass ? g.dk.tensor : dummy;
    const Tensor& dv = dv_pass ? g.dv.tensor : dummy;
    // Scores (2 D per pair), dout.v and ds q for dk (4 D), p dout for dv (2 D).
    rec.dispatch(
        pipe,
        {q.arg(kVec4), k.arg(kVec4), v.arg(kVec4), m.mask.arg(kUint), m.open.arg(kUint), dout.arg(kVec4),
         lse.arg(kFloat), delta.arg(kFloat), dk.arg(), dv.arg()},
        push, group_grid(ctx, groups),
        {dk_pass ? (dv_pass ? "attention_backward_dkdv" : "attention_backward_dk") : "attention_backward_dv",
         s.text(), pairs * (2.0 * double(s.d) * (1 + (dk_pass ? 2 : 0) + (dv_pass ? 1 : 0)) + 4.0),
         8.0 * double(s.nq) * double(s.c) * double(kblocks) + 4.0 * double(s.nk * s.c) * 4});
  };
  dispatch(want_dk, want_dv);
}

}  // namespace

namespace attention_detail {

std::string Shape::text() const {
  return "Nq " + std::to_string(nq) + " x Nk " + std::to_string(nk) + ", " + std::to_string(heads) +
         " heads x " + std::to_string(d) + (masked ? ", masked" : "");
}

void require_shape(const Tensor& t, const uniplane::Shape& want, const std::string& what, const char* name) {
  require(t.defined(), what, std::string(name) + " is undefined");
  require_dtype(t, DType::f32, what);
  require(t.shape() == want, what,
          std::string(name) + " '" + t.name() + "' is " + shape_string(t.shape()) + ", expected " +
              shape_string(want));
}

Shape check_inputs(const Tensor& q, const Tensor& k, const Tensor& v, const Tensor& mask,
                   const AttentionOptions& options, const std::string& what) {
  for (const auto& [t, name] : {std::pair{&q, "q"}, std::pair{&k, "k"}, std::pair{&v, "v"}}) {
    require(t->defined() && t->rank() == 2, what,
            std::string(name) + " must be a rank-2 (rows, C) tensor, got " +
                (t->defined() ? shape_string(t->shape()) : std::string("none")));
    require_dtype(*t, DType::f32, what);
  }
  Shape s;
  s.nq = q.dim(0);
  s.nk = k.dim(0);
  s.c = q.dim(1);
  s.heads = options.heads;
  require(s.nq >= 1 && s.nk >= 1, what,
          "needs at least one query and one key, got q " + shape_string(q.shape()) + " and k " +
              shape_string(k.shape()));
  require(k.dim(1) == s.c && v.shape() == k.shape(), what,
          "k and v must be (Nk, C) with q's C = " + std::to_string(s.c) + ", got k " +
              shape_string(k.shape()) + " and v " + shape_string(v.shape()));
  require(s.heads >= 1 && s.c % s.heads == 0, what,
          "heads = " + std::to_string(s.heads) + " must be positive and divide C = " + std::to_string(s.c));
  s.d = s.c / s.heads;
  require(s.d % 4 == 0 && s.d <= kAttentionMaxHeadDim, what,
          "head_dim = C / heads = " + std::to_string(s.d) + " must be a multiple of 4 and at most " +
              std::to_string(kAttentionMaxHeadDim));
  require(std::isfinite(options.scale) && options.scale >= 0, what,
          "scale must be finite and >= 0 (0: 1/sqrt(head_dim)), got " + std::to_string(options.scale));
  s.scale = options.scale > 0 ? options.scale : float(1.0 / std::sqrt(double(s.d)));
  s.words = (s.nk + 31) / 32;
  s.masked = mask.defined();
  if (s.masked) {
    require_dtype(mask, DType::u32, what);
    require(mask.shape() == uniplane::Shape{s.nq, s.words}, what,
            "mask '" + mask.name() + "' is " + shape_string(mask.shape()) +
                ", expected (Nq, ceil(Nk/32)) = " + shape_string({s.nq, s.words}));
  }
  const auto& caps = q.context().caps();
  const uint64_t big = std::max({q.numel(), k.numel(), s.nq * s.nk});
  require(
      big < (int64_t(1) << 31) && uint64_t(std::max(q.numel(), k.numel())) <= caps.max_texel_buffer_elements,
      what, s.text() + ": tensors of 2^31 elements or past the device's texel buffer size are not supported");
  const uint64_t limit = loop_iteration_limit(caps);
  require(uint64_t(s.words) + kLoopReserve <= limit && uint64_t((s.nq + 7) / 8) + kLoopReserve <= limit, what,
          s.text() + ": too many keys or queries for the loop limit of device '" + caps.name + "'");
  return s;
}

Tensor open_rows(vk::Recorder& rec, const Tensor& mask, const Shape& s) {
  vk::Context& ctx = mask.context();
  const Tensor open = Tensor::empty(ctx, {s.nq}, DType::u32, "attention_open_rows");
  const struct { uint32_t nq, nk, words; } push{uint32_t(s.nq), uint32_t(s.nk), uint32_t(s.words)};
  rec.dispatch(
      ctx.pipelines().get("attention/mask_rows", vk::SpecConstants().set(0, kLocal1D)),
      {mask.arg(kUint), open.arg()}, push, grid_1d(uint64_t(s.nq)),
      {"attention_mask_rows", s.text(), double(s.nq * s.words), double(mask.bytes() + open.bytes())});
  return open;
}

}  // namespace attention_detail

bool attention_fused_supported(vk::Context& ctx) {
  const auto& caps = ctx.caps();
  return caps.subgroup_basic && caps.subgroup_shuffle && caps.subgroup_size >= 8 &&
         caps.subgroup_size % 8 == 0 && caps.max_workgroup_invocations >= fused_local(caps);
}

AttentionChunking attention_chunking(vk::Context& ctx, int64_t nq, int64_t nk,
                                     const AttentionOptions& options) {
  const uint64_t limit = loop_iteration_limit(ctx.caps());
  // A chunk loops over its keys 8 at a time.
  const int64_t max_chunk = limit == UINT64_MAX ? (int64_t(1) << 40) : int64_t(limit - kLoopReserve) * 8;
  int64_t chunk = options.chunk_keys;
  if (chunk > 0) {
    require(chunk % 8 == 0 && chunk <= max_chunk, kOp,
            "chunk_keys = " + std::to_string(chunk) + " must be a multiple of 8 and at most " +
                std::to_string(max_chunk) + " on device '" + ctx.caps().name + "'");
  } else {
    require(chunk == 0, kOp, "chunk_keys must be 0 (automatic) or positive, got " + std::to_string(chunk));
    const int64_t per_chunk = std::max<int64_t>(1, (nq + 7) / 8 * std::max<int64_t>(options.heads, 1));
    const int64_t want = std::max<int64_t>(1, (kTargetGroups + per_chunk - 1) / per_chunk);
    chunk = ((nk + want - 1) / want + 7) / 8 * 8;
    chunk = std::min(std::max(chunk, kMinChunkKeys), max_chunk);
  }
  const int64_t chunks = (std::max<int64_t>(nk, 1) + chunk - 1) / chunk;
  // The combines walk the chunks twice per invocation.
  require(uint64_t(2 * chunks) + kLoopReserve <= limit, kOp,
          std::to_string(chunks) + " chunks of " + std::to_string(chunk) +
              " keys exceed the loop limit of device '" + ctx.caps().name +
              "' in the combine; use larger chunks");
  return {chunk, chunks};
}

void attention_forward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v,
                       const Tensor& mask, const Tensor& out, const Tensor& lse,
                       const AttentionOptions& options) {
  const std::string what = "attention_forward";
  const detail::Shape s = detail::check_inputs(q, k, v, mask, options, what);
  detail::require_shape(out, {s.nq, s.c}, what, "out");
  detail::require_shape(lse, {s.heads, s.nq}, what, "lse");
  for (const Tensor* t : {&q, &k, &v, &mask}) {
    if (!t->defined()) continue;
    require_safe_alias(out, *t, false, what);
    require_safe_alias(lse, *t, false, what);
  }
  require_safe_alias(lse, out, false, what);
  if (use_fused(q.context(), options.kernel, what))
    fused_forward(rec, q, k, v, mask, out, lse, s, options);
  else
    detail::unfused_forward(rec, q, k, v, mask, out, lse, s);
}

void attention_backward(vk::Recorder& rec, const Tensor& q, const Tensor& k, const Tensor& v,
                        const Tensor& mask, const Tensor& out, const Tensor& lse, const Tensor& dout,
                        const AttentionGrads& grads, const AttentionOptions& options) {
  const std::string what = "attention_backward";
  const detail::Shape s = detail::check_inputs(q, k, v, mask, options, what);
  detail::require_shape(out, {s.nq, s.c}, what, "out");
  detail::require_shape(lse, {s.heads, s.nq}, what, "lse");
  detail::require_shape(dout, {s.nq, s.c}, what, "dout");
  const std::pair<const GradOut*, const char*> targets[] = {
      {&grads.dq, "dq"}, {&grads.dk, "dk"}, {&grads.dv, "dv"}};
  for (const auto& [g, name] : targets) {
    if (!g->tensor.defined()) continue;
    detail::require_shape(g->tensor, g == &grads.dq ? uniplane::Shape{s.nq, s.c} : uniplane::Shape{s.nk, s.c},
                          what, name);
    for (const Tensor* t : {&q, &k, &v, &mask, &out, &lse, &dout})
      if (t->defined()) require_safe_alias(g->tensor, *t, false, what);
  }
  for (const auto& [a, b] :
       {std::pair{&grads.dq, &grads.dk}, std::pair{&grads.dq, &grads.dv}, std::pair{&grads.dk, &grads.dv}})
    if (a->tensor.defined() && b->tensor.defined()) require_safe_alias(a->tensor, b->tensor, false, what);
  if (!grads.dq.tensor.defined() && !grads.dk.tensor.defined() && !grads.dv.tensor.defined()) return;
  if (use_fused(q.context(), options.kernel, what))
    fused_backward(rec, q, k, v, mask, out, lse, dout, grads, s, options);
  else
    detail::unfused_backward(rec, q, k, v, mask, dout, grads, s);
}

void attention_mask_from_logits(vk::Recorder& rec, const Tensor& logits, float threshold,
                                const Tensor& bits) {
  const std::string what = "attention_mask_from_logits";
  require(logits.defined() && logits.rank() == 2, what,
          "logits must be (Nq, Nk), got " +
              (logits.defined() ? shape_string(logits.shape()) : std::string("none")));
  require_dtype(logits, DType::f32, what);
  const int64_t nq = logits.dim(0), nk = logits.dim(1), words = (nk + 31) / 32;
  require(bits.defined() && bits.shape() == uniplane::Shape{nq, words}, what,
          "bits must be (Nq, ceil(Nk/32)) = " + shape_string({nq, words}) + ", got " +
              (bits.defined() ? shape_string(bits.shape()) : std::string("none")));
  require_dtype(bits, DType::u32, what);
  require_safe_alias(bits, logits, false, what);
  require(logits.numel() < (int64_t(1) << 31) &&
              uint64_t(logits.numel()) <= logits.context().caps().max_texel_buffer_elements,
          what, "logits " + shape_string(logits.shape()) + " exceed the device's texel buffer size");
  if (bits.numel() == 0) return;
  vk::Context& ctx = logits.context();
  const struct {
    uint32_t nq, nk, words;
    float threshold;
  } push{uint32_t(nq), uint32_t(nk), uint32_t(words), threshold};
  rec.dispatch(ctx.pipelines().get("attention/mask_from_logits", vk::SpecConstants().set(0, kLocal1D)),
               {logits.arg(kFloat), bits.arg()}, push, grid_1d(uint64_t(nq * words)),
               {"attention_mask_from_logits", shape_string(logits.shape()), double(logits.numel()),
                double(logits.bytes() + bits.bytes())});
}

}  // namespace uniplane::ops
