#include "tools/bench/bilinear_bench.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "engine/ops/bilinear_sample.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/bilinear_peer.h"

namespace uniplane::bench {

int run_bilinear_bench(vk::Context& ctx, const BilinearBenchOptions& o, std::ostream& out) {
  const std::string op = "bench bilinear: ";
  if (o.maps < 1 || o.height < 1 || o.width < 1 || o.channels < 1)
    throw Error(op + "maps, height, width and channels must be >= 1");
  if (o.points < 0) throw Error(op + "points must be >= 0");
  if (o.repeats < 1) throw Error(op + "repeats must be >= 1");
  if (o.peer_threads < 1) throw Error(op + "peer threads must be >= 1");
  if (!ctx.profiler()) throw Error(op + "the context needs profiling on for kernel timestamps");
  const int64_t N = o.maps, H = o.height, W = o.width, C = o.channels, P = (int64_t(o.points) + N - 1) / N;
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-1, 1);
  std::vector<float> image(size_t(N * H * W * C)), grad(size_t(N * P * C)), pts(size_t(N * P * 2));
  for (float& x : image) x = u(rng);
  for (float& x : grad) x = u(rng);
  // Projections over the original image's frustum (half a map pixel beyond the texel centres).
  std::uniform_real_distribution<float> ux(-0.5f, float(W) - 0.5f), uy(-0.5f, float(H) - 0.5f);
  for (size_t e = 0; e < pts.size() / 2; ++e) pts[2 * e] = ux(rng), pts[2 * e + 1] = uy(rng);
  const Tensor t_image = Tensor::from(ctx, {N, H, W, C}, image, "image"),
               t_points = Tensor::from(ctx, {N, P, 2}, pts, "points"),
               t_grad = Tensor::from(ctx, {N, P, C}, grad, "grad_out"),
               t_out = Tensor::empty(ctx, {N, P, C}, DType::f32, "out"),
               t_di = Tensor::empty(ctx, {N, H, W, C}, DType::f32, "dimage"),
               t_dp = Tensor::empty(ctx, {N, P, 2}, DType::f32, "dpoints");
  const ProfiledTiming fwd = time_profiled(ctx, o.repeats, [&] {
    vk::Recorder rec(ctx);
    ops::bilinear_sample(rec, t_image, t_points, t_out);
    rec.submit_and_wait();
  });
  const ProfiledTiming bwd = time_profiled(ctx, o.repeats, [&] {
    vk::Recorder rec(ctx);
    ops::bilinear_sample_backward(rec, t_image, t_points, t_grad, {{t_di, false}, {t_dp, false}});
    rec.submit_and_wait();
  });
  const PeerBilinearProblem problem{N, H, W, C, P, &image, &pts, &grad};
  std::vector<PeerBilinearResult> peers{cpu_bilinear(problem, o.repeats, o.peer_threads)};
  if (o.peer_threads > 1) peers.push_back(cpu_bilinear(problem, o.repeats, 1));

  const auto got_out = t_out.download<float>(), got_di = t_di.download<float>(),
             got_dp = t_dp.download<float>();
  out << "bilinear on " << ctx.caps().name << ": " << N << " maps " << H << "x" << W << "x" << C << ", " << P
      << " points per map (" << N * P << " in all, uniform over the image frustum), zeros padding, median of "
      << o.repeats << "\n";
  out << "  pass      MFLOP     MB | kernel ms  GFLOP/s  GB/s | wall ms";
  for (const auto& peer : peers) out << " | CPU " << peer.threads << " thr ms  GB/s";
  out << " | ratio kernel (wall) | max rel err\n";
  bool ok = true;
  const ProfiledTiming* timings[2] = {&fwd, &bwd};
  const char* names[2] = {"forward ", "backward"};
  for (int k = 0; k < 2; ++k) {
    const ProfiledTiming& t = *timings[k];
    double best = 1e30, err = 0;
    out << "  " << names[k] << fmt("%9.1f", t.flops * 1e-6) << fmt("%7.1f", t.bytes * 1e-6) << " |"
        << fmt("%10.3f", t.gpu_ms) << fmt("%9.2f", t.flops / (t.gpu_ms * 1e6))
        << fmt("%6.1f", t.bytes / (t.gpu_ms * 1e6)) << " |" << fmt("%8.3f", t.wall_ms);
    for (const auto& peer : peers) {
      const double ms = median(k == 0 ? peer.forward_seconds : peer.backward_seconds) * 1e3;
      best = std::min(best, ms);
      err = std::max(err, k == 0 ? max_rel_err(got_out, peer.out)
                                 : std::max(max_rel_err(got_di, peer.grad_image),
                                            max_rel_err(got_dp, peer.grad_points)));
      // The peer moves the bytes the shader declares for the same pass.
      out << " |" << fmt("%11.3f", ms) << fmt("%6.1f", t.bytes / (ms * 1e6));
    }
    out << " |" << fmt("%8.3f", best / t.gpu_ms) << " (" << fmt("%.3f", best / t.wall_ms) << ")   | "
        << fmt("%.2e", err) << "\n";
    ok = ok && err <= 1e-4;
  }
  out << "  backward dispatches, last repeat (ms):";
  for (const auto& [name, ms] : bwd.last) out << " " << name << " " << fmt("%.2f", ms);
  out << "\n";
  out << "  ratio = faster CPU peer time / shader time (> 1: the shader is faster); FLOPs and bytes as the "
         "op "
         "declares them (backward: bin, scan, scatter, sort, image gather and point gradient together)\n";
  return ok ? 0 : 1;
}

}  // namespace uniplane::bench
