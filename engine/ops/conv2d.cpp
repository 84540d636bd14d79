#include "engine/ops/conv2d.h"

#include <algorithm>
#include <string>

#include "engine/ops/gemm.h"
#include "engine/ops/linear.h"
#include "engine/ops/op_util.h"
#include "engine/vk/context.h"
#include "engine/vk/pipeline_cache.h"

namespace uniplane::ops {

namespace {

constexpr VkFormat kVec4 = VK_FORMAT_R32G32B32A32_SFLOAT;
constexpr VkFormat kScalar = VK_FORMAT_R32_SFLOAT;
constexpr uint32_t kRowsPerChunk = 256;  // direct_dw: fixed, so the weight gradient's summation order is too
constexpr int64_t kChunkRowAlign = 64;   // im2col chunks start at multiples of 64 output pixels
constexpr uint32_t kPackTexels = 4;      // im2col_pack: packed texels per invocation, where k4 allows
constexpr uint32_t kDepthwiseOx = 4;     // depthwise(_dx): pixels along x per invocation

// Matches shaders/conv2d/conv_push.glsl (the geometry goes in specialization constants 10-20).
struct ConvPush {
  uint32_t total, m0, rows_per_chunk, pixels, accumulate;
};

// The checked geometry of one convolution.
struct Geometry {
  int64_t n, h, w, cin, ho, wo, cout, k;
  int64_t pixels() const { return n * ho * wo; }
};

void require_f32(const Tensor& t, const char* what, int rank, const std::string& op) {
  require(t.defined(), op, std::string(what) + " is undefined");
  require_dtype(t, DType::f32, op);
  require(t.rank() == rank, op,
          std::string(what) + " '" + t.name() + "' is " + shape_string(t.shape()) + ", expected rank " +
              std::to_string(rank));
}

Geometry check(const std::string& op, const Tensor& x, const Tensor& weight, const Conv2dParams& p,
               const Tensor& y) {
  require_f32(x, "x", 4, op);
  require_f32(weight, "weight", 4, op);
  require_f32(y, "y", 4, op);
  require(std::string(activation_name(p.activation)) != "?", op, "unknown activation");
  require(p.groups >= 1, op, "groups must be >= 1");
  Geometry g{x.dim(0), x.dim(1), x.dim(2), x.dim(3), 0, 0, weight.dim(0), p.kernel};
  require(g.cin % p.groups == 0 && g.cout % p.groups == 0, op,
          std::to_string(g.cin) + " input and " + std::to_string(g.cout) +
              " output channels are not divisible by " + std::to_string(p.groups) + " groups");
  require(weight.dim(1) == p.kernel && weight.dim(2) == p.kernel && weight.dim(3) == g.cin / p.groups, op,
          "weight " + shape_string(weight.shape()) + " is not Cout x " + std::to_string(p.kernel) + " x " +
              std::to_string(p.kernel) + " x " + std::to_string(g.cin / p.groups));
  g.ho = conv2d_output_size(g.h, p);
  g.wo = conv2d_output_size(g.w, p);
  require(y.dim(0) == g.n && y.dim(1) == g.ho && y.dim(2) == g.wo && y.dim(3) == g.cout, op,
          "y is " + shape_string(y.shape()) + ", expected " + shape_string({g.n, g.ho, g.wo, g.cout}));
  const int64_t big = int64_t(1) << 31;
  require(x.numel() < big && y.numel() < big && weight.numel() < big, op,
          "tensors of 2^31 or more elements are not supported");
  return g;
}

ConvPush push_for(const Geometry& g) {
  ConvPush c{};
  c.pixels = uint32_t(g.pixels());
  c.rows_per_chunk = kRowsPerChunk;
  return c;
}

// A conv2d shader specialised for this geometry (shaders/conv2d/conv_push.glsl), plus `spec`, with
// `local` invocations per workgroup.
const vk::Pipeline& conv_pipeline(vk::Context& ctx, const char* shader, const Geometry& g,
                                  const Conv2dParams& p, vk::SpecConstants spec, uint32_t local = kLocal1D) {
  const int64_t values[] = {
      g.h, g.w, g.cin, g.ho, g.wo, g.cout, g.k, p.stride, p.padding, g.cin / p.groups, g.cout / p.groups};
  for (uint32_t i = 0; i < 11; ++i) spec.set(10 + i, uint32_t(values[i]));
  return ctx.pipelines().get(shader, spec.set(0, local));
}

void require_texels(vk::Context& ctx, const Tensor& t, uint32_t width, const std::string& op) {
  require(uint64_t(t.numel()) / width <= ctx.caps().max_texel_buffer_elements, op,
          "'" + t.name() + "' exceeds the device's texel buffer size");
}

const vk::Pipeline& pipeline(vk::Context& ctx, const char* shader, vk::SpecConstants spec) {
  return ctx.pipelines().get(shader, spec.set(0, kLocal1D));
}

std::string geometry_string(const Geometry& g, const Conv2dParams& p) {
  return shape_string({g.n, g.h, g.w, g.cin}) + "->" + std::to_string(g.cout) + " k" + std::to_string(g.k) +
         " s" + std::to_string(p.stride) + " g" + std::to_string(p.groups);
}

// Rows of the patch matrix per im2col chunk (a multiple of kChunkRowAlign unless it is all rows).
int64_t patch_rows_per_chunk(vk::Context& ctx, const Geometry& g, const Conv2dParams& p) {
  const int64_t row_bytes = 4 * g.k * g.k * g.cin;
  uint64_t limit = std::min<uint64_t>(ctx.caps().max_storage_buffer_range,
                                      uint64_t(ctx.caps().max_texel_buffer_elements) * 4);
  if (p.max_patch_bytes != 0) limit = std::min(limit, p.max_patch_bytes);
  int64_t rows = int64_t(limit) / row_bytes;
  if (rows >= g.pixels()) return g.pixels();
  rows = rows / kChunkRowAlign * kChunkRowAlign;
  require(rows >= 1, "conv2d", "one patch-matrix row chunk exceeds the device's binding limits");
  return rows;
}

// Patch matrix rows [m0, m0 + rows) into col (rows x k k Cin).
void im2col(vk::Recorder& rec, const Tensor& x, const Geometry& g, const Conv2dParams& p, int64_t m0,
            int64_t rows, const Tensor& col) {
  vk::Context& ctx = x.context();
  const uint32_t width = g.cin % 4 == 0 ? 4 : 1;
  require_texels(ctx, x, width, "conv2d im2col");
  ConvPush c = push_for(g);
  c.m0 = uint32_t(m0);
  c.total = uint32_t(col.numel() / width);
  const double bytes = 8.0 * double(col.numel());
  rec.dispatch(conv_pipeline(ctx, "conv2d/im2col", g, p, vk::SpecConstants().set(1, width)),
               {x.arg(width == 4 ? kVec4 : kScalar), col.arg(), col.arg()}, c, grid_1d(c.total),
               {"conv2d_im2col", std::to_string(rows) + "x" + std::to_string(g.k * g.k * g.cin), 0.0, bytes});
}

// y2 (pixels x Cout) = act(patches(x) w2^T + bias) (+ beta y2), the patch matrix written straight into
// the GEMM's packed A by shaders/conv2d/im2col_pack.
void implicit_gemm(vk::Recorder& rec, const Tensor& x, const Geometry& g, const Conv2dParams& p,
                   const Tensor& w2, const GemmOptions& gemm_opt, const Tensor& y2) {
  vk::Context& ctx = x.context();
  const uint32_t width = g.cin % 4 == 0 ? 4 : 1;
  const int64_t kdim = g.k * g.k * g.cin;
  require_texels(ctx, x, width, "conv2d implicit-gemm");
  const GemmPackA pack_a = [&](vk::Recorder& r, uint32_t row0, uint32_t rows, uint32_t k4,
                               const Tensor& packed) {
    ConvPush c = push_for(g);
    c.m0 = row0;
    c.total = rows;
    const uint32_t blocks = uint32_t(packed.numel() / (4 * 8 * int64_t(k4)));
    // k4 is a multiple of the GEMM tile's k-unroll / 4 (2 for ku8): as many texels as divide it.
    const uint32_t texels = k4 % kPackTexels == 0 ? kPackTexels : k4 % 2 == 0 ? 2 : 1;
    // Workgroups along one 8-row block no wider than it needs, split evenly (K = 27 needs 16
    // invocations; llvmpipe runs the idle subgroups of a wider workgroup anyway).
    const uint32_t per_block = k4 * 8 / texels,
                   local = div_up(div_up(per_block, div_up(per_block, kLocal1D)), 8u) * 8;
    r.dispatch(conv_pipeline(ctx, "conv2d/im2col_pack", g, p,
                             vk::SpecConstants().set(1, width).set(2, k4).set(3, texels), local),
               {x.arg(width == 4 ? kVec4 : kScalar), packed.arg(kVec4)}, c,
               {div_up(per_block, local), blocks, 1},
               {"conv2d_im2col_pack", std::to_string(rows) + "x" + std::to_string(kdim), 0.0,
                4.0 * double(packed.numel()) * 2.0});
  };
  gemm_packed_a(rec, g.pixels(), kdim, pack_a, w2, y2, gemm_opt);
}

// Input gradient of a stride-1 implicit-gemm convolution as another one: dx = conv(dz, flipped weight)
// with padding k - 1 - pad (no patch-matrix gradient, no col2im).
void implicit_gemm_dx(vk::Recorder& rec, const Tensor& dz2, const Tensor& weight, const Geometry& g,
                      const Conv2dParams& p, const GradOut& dx) {
  vk::Context& ctx = dz2.context();
  const Tensor wt = Tensor::empty(ctx, {g.cin, g.k, g.k, g.cout}, DType::f32, "conv2d.flipped_weight");
  ConvPush c = push_for(g);
  c.total = uint32_t(wt.numel());
  rec.dispatch(conv_pipeline(ctx, "conv2d/flip_weight", g, p, vk::SpecConstants()),
               {weight.arg(kScalar), wt.arg()}, c, grid_1d(c.total),
               {"conv2d_flip_weight", shape_string(weight.shape()), 0.0, 8.0 * double(wt.numel())});
  Conv2dParams q = p;
  q.padding = p.kernel - 1 - p.padding;
  q.activation = Activation::none;
  const Geometry gt{g.n, g.ho, g.wo, g.cout, g.h, g.w, g.cin, g.k};
  GemmOptions o;
  o.trans_b = true;
  o.beta = dx.accumulate ? 1.0f : 0.0f;
  implicit_gemm(rec, dz2.reshape({g.n, g.ho, g.wo, g.cout}), gt, q, wt.reshape({g.cin, g.k * g.k * g.cout}),
                o, dx.tensor.reshape({g.n * g.h * g.w, g.cin}));
}

// The depthwise weight (C x k x k) tap-major, k x k x C (shaders/conv2d/depthwise_taps.comp).
Tensor depthwise_taps(vk::Recorder& rec, const Tensor& weight, const Geometry& g, const Conv2dParams& p) {
  vk::Context& ctx = weight.context();
  const Tensor wt = Tensor::empty(ctx, {g.k, g.k, g.cout}, DType::f32, "conv2d.depthwise_taps");
  ConvPush c = push_for(g);
  c.total = uint32_t(wt.numel());
  rec.dispatch(conv_pipeline(ctx, "conv2d/depthwise_taps", g, p, vk::SpecConstants()),
               {weight.arg(kScalar), wt.arg()}, c, grid_1d(c.total),
               {"conv2d_depthwise_taps", shape_string(weight.shape()), 0.0, 8.0 * double(wt.numel())});
  return wt;
}

// Backward of the depthwise scheme: dx by the gather depthwise_dx, dW by per-output-row partials
// (depthwise_dw) summed in row order by linear/column_sum.
void depthwise_backward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Geometry& g,
                        const Conv2dParams& p, const Tensor& dz2, const Conv2dGrads& grads) {
  const std::string op = "conv2d_backward depthwise";
  vk::Context& ctx = x.context();
  const uint32_t width = g.cin % 4 == 0 ? 4 : 1;
  const VkFormat fmt = width == 4 ? kVec4 : kScalar;
  require_texels(ctx, dz2, width, op);
  require_texels(ctx, x, width, op);
  require_texels(ctx, weight, 1, op);
  const double macs = double(g.pixels()) * double(g.cout) * double(g.k * g.k);
  if (grads.dx.tensor.defined()) {
    // Pixels per invocation: a multiple of the stride (depthwise_dx.comp).
    const uint32_t ox = kDepthwiseOx % uint32_t(p.stride) == 0 ? kDepthwiseOx : uint32_t(p.stride);
    ConvPush c = push_for(g);
    c.total = uint32_t(g.n * g.h * div_up(uint32_t(g.w), ox) * (g.cin / width));
    c.accumulate = grads.dx.accumulate ? 1u : 0u;
    const Tensor& dx = grads.dx.tensor;
    const Tensor wt = depthwise_taps(rec, weight, g, p);
    require_texels(ctx, wt, width, op);
    rec.dispatch(
        conv_pipeline(ctx, "conv2d/depthwise_dx", g, p, vk::SpecConstants().set(1, width).set(2, ox)),
        {dz2.arg(fmt), wt.arg(fmt), dx.arg(), dx.arg()}, c, grid_1d(c.total),
        {"conv2d_backward_dx depthwise", geometry_string(g, p), 2.0 * macs,
         4.0 * double(dz2.numel() + weight.numel() + 2 * x.numel())});
  }
  if (!grads.dweight.tensor.defined()) return;
  const int64_t rows = g.n * g.ho;  // one partial per output row
  require(rows <= int64_t(ctx.caps().max_workgroup_count[1]), op,
          "too many output rows for the device's grid");
  const uint32_t nw = uint32_t(weight.numel());
  const bool direct = rows == 1;
  const Tensor partials = direct ? grads.dweight.tensor
                                 : Tensor::empty(ctx, {rows, int64_t(nw)}, DType::f32, "conv2d.dw.partials");
  ConvPush c = push_for(g);
  c.total = uint32_t(g.k) * uint32_t(g.cout) / width;  // one invocation per (row of taps, channel block)
  c.accumulate = direct && grads.dweight.accumulate ? 1u : 0u;
  rec.dispatch(conv_pipeline(ctx, "conv2d/depthwise_dw", g, p, vk::SpecConstants().set(1, width)),
               {dz2.arg(fmt), x.arg(fmt), partials.arg()}, c, {div_up(c.total, kLocal1D), uint32_t(rows), 1},
               {"conv2d_backward_dw depthwise", geometry_string(g, p), 2.0 * macs,
                4.0 * double(dz2.numel() * g.k + partials.numel())});
  if (direct) return;
  struct {
    uint32_t chunks, cols, accumulate;
  } push2{uint32_t(rows), nw, grads.dweight.accumulate ? 1u : 0u};
  rec.dispatch(pipeline(ctx, "linear/column_sum", vk::SpecConstants()),
               {partials.arg(), grads.dweight.tensor.arg()}, push2, grid_1d(nw),
               {"conv2d_dw_chunk_sum", std::to_string(rows) + "x" + std::to_string(nw), double(rows) * nw,
                4.0 * (double(rows) * nw + 2.0 * nw)});
}

}  // namespace

int64_t conv2d_output_size(int64_t in, const Conv2dParams& p) {
  require(p.kernel >= 1 && p.stride >= 1 && p.padding >= 0, "conv2d",
          "kernel and stride must be >= 1 and padding >= 0");
  const int64_t span = in + 2 * p.padding - p.kernel;
  require(in >= 1 && span >= 0, "conv2d",
          "a " + std::to_string(p.kernel) + "x" + std::to_string(p.kernel) + " kernel with padding " +
              std::to_string(p.padding) + " does not fit an input of " + std::to_string(in));
  return span / p.stride + 1;
}

std::string conv2d_scheme(vk::Context& ctx, const Conv2dParams& p, int64_t cin, int64_t cout) {
  const bool ctx_packs = gemm_accepts_packed_a(ctx, p.kernel * p.kernel * cin);
  const bool pointwise = p.groups == 1 && p.kernel == 1 && p.stride == 1 && p.padding == 0;
  if (!p.scheme.empty()) {
    const bool applies = p.scheme == "direct" || (p.scheme == "gemm" && pointwise) ||
                         (p.scheme == "im2col+gemm" && p.groups == 1) ||
                         (p.scheme == "implicit-gemm" && p.groups == 1 && ctx_packs) ||
                         (p.scheme == "depthwise" && p.groups == cin && p.groups == cout);
    require(applies, "conv2d",
            "scheme '" + p.scheme +
                "' does not apply (schemes: gemm for 1x1 stride-1 unpadded, im2col+gemm for groups 1, " +
                "implicit-gemm for groups 1 where the GEMM packs operands, depthwise for groups == " +
                "channels, direct for any)");
    return p.scheme;
  }
  if (p.groups == 1) return pointwise ? "gemm" : ctx_packs ? "implicit-gemm" : "im2col+gemm";
  if (p.groups == cin && p.groups == cout) return "depthwise";
  return "direct";
}

void conv2d_forward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Tensor& bias,
                    const Conv2dParams& p, const Tensor& y) {
  const std::string op = "conv2d";
  const Geometry g = check(op, x, weight, p, y);
  if (bias.defined()) {
    require_f32(bias, "bias", 1, op);
    require(bias.dim(0) == g.cout, op,
            "the bias has " + std::to_string(bias.dim(0)) + " values for " + std::to_string(g.cout) +
                " output channels");
  }
  vk::Context& ctx = x.context();
  const std::string scheme = conv2d_scheme(ctx, p, g.cin, g.cout);
  const int64_t m = g.pixels(), kdim = g.k * g.k * (g.cin / p.groups);
  const Tensor y2 = y.reshape({m, g.cout});
  const Tensor w2 = weight.reshape({g.cout, kdim});
  GemmOptions gemm_opt;
  gemm_opt.trans_b = true;
  gemm_opt.bias = bias;
  gemm_opt.activation = p.activation;
  if (scheme == "gemm") {
    gemm(rec, x.reshape({m, g.cin}), w2, y2, gemm_opt);
    return;
  }
  if (scheme == "implicit-gemm") {
    gemm_opt.max_packed_bytes = p.max_patch_bytes;
    implicit_gemm(rec, x, g, p, w2, gemm_opt, y2);
    return;
  }
  if (scheme == "im2col+gemm") {
    const int64_t chunk = patch_rows_per_chunk(ctx, g, p);
    for (int64_t m0 = 0; m0 < m; m0 += chunk) {
      const int64_t rows = std::min(chunk, m - m0);
      const Tensor col = Tensor::empty(ctx, {rows, kdim}, DType::f32, "conv2d.patches");
      im2col(rec, x, g, p, m0, rows, col);
      gemm(rec, col, w2, y2.slice(m0, m0 + rows), gemm_opt);
    }
    return;
  }
  const bool depthwise = scheme == "depthwise";
  const uint32_t width = depthwise && g.cout % 4 == 0 ? 4 : 1;
  require_texels(ctx, x, width, op);
  require_texels(ctx, weight, 1, op);
  ConvPush c = push_for(g);
  c.total = depthwise ? uint32_t(g.n * g.ho * div_up(uint32_t(g.wo), kDepthwiseOx) * (g.cout / width))
                      : uint32_t(y.numel() / width);
  const VkFormat fmt = width == 4 ? kVec4 : kScalar;
  const Tensor& b = bias.defined() ? bias : weight;
  const double flops = 2.0 * double(y.numel()) * double(kdim) + (bias.defined() ? double(y.numel()) : 0.0);
  const double bytes = 4.0 * double(x.numel() + weight.numel() + y.numel());
  const vk::OpStats stats{op + " " + scheme, geometry_string(g, p), flops, bytes};
  if (depthwise) {
    const auto& pl = conv_pipeline(ctx, "conv2d/depthwise", g, p,
                                   vk::SpecConstants()
                                       .set(1, width)
                                       .set(2, uint32_t(p.activation))
                                       .set_bool(3, bias.defined())
                                       .set(4, kDepthwiseOx));
    const Tensor wt = depthwise_taps(rec, weight, g, p);
    require_texels(ctx, wt, width, op);
    rec.dispatch(pl, {x.arg(fmt), wt.arg(fmt), b.arg(kScalar), y.arg(), y.arg()}, c, grid_1d(c.total), stats);
  } else {
    const auto& pl =
        conv_pipeline(ctx, "conv2d/direct", g, p,
                      vk::SpecConstants().set(1, uint32_t(p.activation)).set_bool(2, bias.defined()));
    rec.dispatch(pl, {x.arg(kScalar), weight.arg(kScalar), b.arg(kScalar), y.arg()}, c, grid_1d(c.total),
                 stats);
  }
}

void conv2d_backward(vk::Recorder& rec, const Tensor& x, const Tensor& weight, const Conv2dParams& p,
                     const Tensor& y, const Tensor& dy, const Conv2dGrads& grads) {
  const std::string op = "conv2d_backward";
  const Geometry g = check(op, x, weight, p, y);
  require_f32(dy, "dy", 4, op);
  require(dy.shape() == y.shape(), op,
          "dy " + shape_string(dy.shape()) + " and y " + shape_string(y.shape()) + " must have one shape");
  for (const auto& [gr, ref] : {std::pair{&grads.dx, &x}, std::pair{&grads.dweight, &weight}})
    if (gr->tensor.defined()) {
      require_dtype(gr->tensor, DType::f32, op);
      require(gr->tensor.shape() == ref->shape(), op,
              "the gradient '" + gr->tensor.name() + "' is " + shape_string(gr->tensor.shape()) +
                  ", expected " + shape_string(ref->shape()));
    }
  vk::Context& ctx = x.context();
  const int64_t m = g.pixels(), kdim = g.k * g.k * (g.cin / p.groups);
  const Tensor y2 = y.reshape({m, g.cout}), dy2 = dy.reshape({m, g.cout});
  // dz = dy act'(y), and the bias gradient (fixed row chunks: deterministic).
  Tensor dz2 = dy2;
  if (p.activation != Activation::none || grads.dbias.tensor.defined()) {
    dz2 = Tensor::empty(ctx, {m, g.cout}, DType::f32, "conv2d.dz");
    bias_act_backward(rec, p.activation, y2, dy2, dz2, grads.dbias);
  }
  const bool want_dx = grads.dx.tensor.defined(), want_dw = grads.dweight.tensor.defined();
  if (!want_dx && !want_dw) return;
  const std::string scheme = conv2d_scheme(ctx, p, g.cin, g.cout);
  const Tensor w2 = weight.reshape({g.cout, kdim});
  if (scheme == "gemm") {
    const Tensor x2 = x.reshape({m, g.cin});
    if (want_dw) {
      GemmOptions o;  // dW (Cout x Cin) = dz^T x
      o.trans_a = true;
      o.beta = grads.dweight.accumulate ? 1.0f : 0.0f;
      gemm(rec, dz2, x2, grads.dweight.tensor.reshape({g.cout, kdim}), o);
    }
    if (want_dx) {
      GemmOptions o;  // dx (pixels x Cin) = dz W
      o.beta = grads.dx.accumulate ? 1.0f : 0.0f;
      gemm(rec, dz2, w2, grads.dx.tensor.reshape({m, g.cin}), o);
    }
    return;
  }
  if (scheme == "im2col+gemm" || scheme == "implicit-gemm") {
    // Stride 1 on the packed GEMM path: dx is itself an implicit-gemm convolution of dz.
    const bool dx_implicit = want_dx && scheme == "implicit-gemm" && p.stride == 1 &&
                             p.padding <= p.kernel - 1 && gemm_accepts_packed_a(ctx, g.k * g.k * g.cout);
    if (dx_implicit) implicit_gemm_dx(rec, dz2, weight, g, p, grads.dx);
    if (!want_dw && dx_implicit) return;
    // The patch matrix (dW's operand) and its gradient, in full (col2im gathers over all output pixels).
    const Tensor col = Tensor::empty(ctx, {m, kdim}, DType::f32, "conv2d.patches");
    require(uint64_t(col.bytes()) <= ctx.caps().max_storage_buffer_range &&
                uint64_t(col.numel()) <= ctx.caps().max_texel_buffer_elements,
            op, "the patch matrix (" + shape_string(col.shape()) + ") exceeds one binding of the device");
    if (want_dw) {
      im2col(rec, x, g, p, 0, m, col);
      GemmOptions o;  // dW (Cout x k k Cin) = dz^T col
      o.trans_a = true;
      o.beta = grads.dweight.accumulate ? 1.0f : 0.0f;
      gemm(rec, dz2, col, grads.dweight.tensor.reshape({g.cout, kdim}), o);
    }
    if (want_dx && !dx_implicit) {
      const Tensor& dcol = col;  // reused: dW has been recorded before (the recorder orders the hazard)
      gemm(rec, dz2, w2, dcol, GemmOptions{});  // dcol (pixels x k k Cin) = dz W
      const uint32_t width = g.cin % 4 == 0 ? 4 : 1;
      require_texels(ctx, dcol, width, op);
      ConvPush c = push_for(g);
      c.total = uint32_t(x.numel() / width);
      c.accumulate = grads.dx.accumulate ? 1u : 0u;
      const Tensor& dx = grads.dx.tensor;
      rec.dispatch(conv_pipeline(ctx, "conv2d/col2im", g, p, vk::SpecConstants().set(1, width)),
                   {dcol.arg(width == 4 ? kVec4 : kScalar), dx.arg(), dx.arg()}, c, grid_1d(c.total),
                   {"conv2d_col2im", geometry_string(g, p), double(col.numel()),
                    4.0 * double(col.numel() + 2 * x.numel())});
    }
    return;
  }
  if (scheme == "depthwise") {
    depthwise_backward(rec, x, weight, g, p, dz2, grads);
    return;
  }
  // The grouped direct scheme.
  require_texels(ctx, dz2, 1, op);
  require_texels(ctx, x, 1, op);
  const double macs = double(m) * double(g.cout) * double(kdim);
  if (want_dx) {
    ConvPush c = push_for(g);
    c.total = uint32_t(x.numel());
    c.accumulate = grads.dx.accumulate ? 1u : 0u;
    rec.dispatch(conv_pipeline(ctx, "conv2d/direct_dx", g, p, vk::SpecConstants()),
                 {dz2.arg(kScalar), weight.arg(kScalar), grads.dx.tensor.arg()}, c, grid_1d(c.total),
                 {"conv2d_backward_dx " + scheme, geometry_string(g, p), 2.0 * macs,
                  4.0 * double(dz2.numel() + weight.numel() + 2 * x.numel())});
  }
  if (want_dw) {
    const uint32_t chunks = div_up(uint64_t(m), kRowsPerChunk);
    require(chunks <= ctx.caps().max_workgroup_count[1], op, "too many output pixels for the device's grid");
    const uint32_t nw = uint32_t(weight.numel());
    const bool direct = chunks == 1;
    const Tensor partials =
        direct ? grads.dweight.tensor
               : Tensor::empty(ctx, {int64_t(chunks), int64_t(nw)}, DType::f32, "conv2d.dw.partials");
    ConvPush c = push_for(g);
    c.total = nw;
    c.accumulate = direct && grads.dweight.accumulate ? 1u : 0u;
    rec.dispatch(conv_pipeline(ctx, "conv2d/direct_dw", g, p, vk::SpecConstants()),
                 {dz2.arg(kScalar), x.arg(kScalar), partials.arg()}, c, {div_up(nw, kLocal1D), chunks, 1},
                 {"conv2d_backward_dw " + scheme, geometry_string(g, p), 2.0 * macs,
                  4.0 * double(dz2.numel() + x.numel() + partials.numel())});
    if (!direct) {
      struct {
        uint32_t chunks, cols, accumulate;
      } push2{chunks, nw, grads.dweight.accumulate ? 1u : 0u};
      rec.dispatch(pipeline(ctx, "linear/column_sum", vk::SpecConstants()),
                   {partials.arg(), grads.dweight.tensor.arg()}, push2, grid_1d(nw),
                   {"conv2d_dw_chunk_sum", std::to_string(chunks) + "x" + std::to_string(nw),
                    double(chunks) * nw, 4.0 * (double(chunks) * nw + 2.0 * nw)});
    }
  }
}

}  // namespace uniplane::ops
