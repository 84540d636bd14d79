#include "tools/bench/raster_bench.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "engine/ops/plane_raster.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/context.h"
#include "engine/vk/profiler.h"
#include "tools/bench/bench_util.h"
#include "tools/bench/raster_peer.h"

namespace uniplane::bench {

namespace {

struct HostScene {
  std::vector<float> intrinsics, poses, normals, offsets, centres, axes, radii, colours, grad;
};

void push3(std::vector<float>& v, float x, float y, float z) {
  v.insert(v.end(), {x, y, z});
}

// Views side by side along x with a small yaw spread; planes tilted up to ~35° from facing the cameras,
// centres spread over the frustum from 1.5 to 6 m, radii 0.3-1.2 m with ±20% per bin, random colours.
HostScene make_scene(int views, int64_t h, int64_t w, int planes, int bins, uint32_t seed) {
  std::mt19937 rng(seed);
  const auto uni = [&](float lo, float hi) { return std::uniform_real_distribution<float>(lo, hi)(rng); };
  HostScene s;
  for (int v = 0; v < views; ++v) {
    const float f = 0.9f * float(w), yaw = 0.03f * float(v - views / 2);
    s.intrinsics.insert(s.intrinsics.end(), {f, f, 0.5f * float(w - 1), 0.5f * float(h - 1)});
    const float c = std::cos(yaw), sn = std::sin(yaw);
    s.poses.insert(s.poses.end(), {c, 0, sn, 0.05f * float(v), 0, 1, 0, 0, -sn, 0, c, 0, 0, 0, 0, 1});
  }
  for (int i = 0; i < planes; ++i) {
    float nx = uni(-0.7f, 0.7f), ny = uni(-0.7f, 0.7f), nz = -1;
    const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
    nx /= len, ny /= len, nz /= len;
    const float z = uni(1.5f, 6), cx = uni(-0.6f, 0.6f) * z, cy = uni(-0.45f, 0.45f) * z;
    push3(s.normals, nx, ny, nz);
    s.offsets.push_back(-(nx * cx + ny * cy + nz * z));
    push3(s.centres, cx, cy, z);
    // u = normalize(n × e_x), a unit in-plane axis
    const float ux = 0, uy = nz, uz = -ny, ul = std::sqrt(uy * uy + uz * uz);
    push3(s.axes, ux, uy / ul, uz / ul);
    const float base = uni(0.3f, 1.2f);
    for (int k = 0; k < bins; ++k) s.radii.push_back(base * uni(0.8f, 1.2f));
    push3(s.colours, uni(0, 1), uni(0, 1), uni(0, 1));
  }
  s.grad.resize(size_t(views) * size_t(h * w) * 3);
  for (float& g : s.grad) g = uni(-1, 1);
  return s;
}

bool parse_size(const std::string& text, int64_t& w, int64_t& h) {
  int a = 0, b = 0;
  char tail = 0;
  if (std::sscanf(text.c_str(), "%dx%d%c", &a, &b, &tail) != 2 || a < 1 || b < 1) return false;
  w = a, h = b;
  return true;
}

}  // namespace

int run_raster_bench(vk::Context& ctx, const RasterBenchOptions& o, std::ostream& out) {
  const std::string op = "bench raster: ";
  if (o.views < 1 || o.bins < 1 || o.repeats < 1 || o.peer_threads < 1)
    throw Error(op + "views, bins, repeats and peer threads must be >= 1");
  if (o.planes.empty() || o.sizes.empty())
    throw Error(op + "at least one plane count and one size are needed");
  if (!ctx.profiler()) throw Error(op + "the context needs profiling on for kernel timestamps");
  ops::PlaneRasterOptions ro;
  ro.tau = o.tau;
  ro.background = {0.1f, 0.1f, 0.1f};
  out << "raster on " << ctx.caps().name << ": " << o.views << " views, " << o.bins << " boundary bins, tau "
      << o.tau << ", median of " << o.repeats << "\n";
  out << "  planes    size |  fwd ms  GFLOP/s  GB/s | CPU " << o.peer_threads
      << " thr ms  ratio |  bwd ms  GFLOP/s  GB/s | fwd mismatched pixels\n";
  bool ok = true;
  for (const int planes : o.planes) {
    for (const std::string& size : o.sizes) {
      int64_t w = 0, h = 0;
      if (!parse_size(size, w, h)) throw Error(op + "size '" + size + "' is not WxH");
      const HostScene s = make_scene(o.views, h, w, planes, o.bins, 7);
      const int64_t V = o.views, P = planes, K = o.bins;
      const ops::RasterCameras cam{Tensor::from(ctx, {V, 4}, s.intrinsics, "intrinsics"),
                                   Tensor::from(ctx, {V, 4, 4}, s.poses, "cam_to_world"), h, w};
      const ops::RasterPlanes pl{
          Tensor::from(ctx, {P, 3}, s.normals, "normals"), Tensor::from(ctx, {P}, s.offsets, "offsets"),
          Tensor::from(ctx, {P, 3}, s.centres, "centres"), Tensor::from(ctx, {P, 3}, s.axes, "axes"),
          Tensor::from(ctx, {P, K}, s.radii, "radii"),     Tensor::from(ctx, {P, 3}, s.colours, "colours")};
      const Tensor colour = Tensor::empty(ctx, {V, h, w, 3}, DType::f32, "colour");
      const Tensor grad = Tensor::from(ctx, {V, h, w, 3}, s.grad, "grad_colour");
      const ProfiledTiming fwd = time_profiled(ctx, o.repeats, [&] {
        vk::Recorder rec(ctx);
        ops::plane_raster(rec, cam, pl, {colour, {}, {}}, ro);
        rec.submit_and_wait();
      });
      ProfiledTiming bwd;
      if (o.backward) {
        std::vector<Tensor> g;
        for (const Tensor* t : {&pl.normals, &pl.offsets, &pl.centres, &pl.axes, &pl.radii, &pl.colours})
          g.push_back(Tensor::empty(ctx, t->shape(), DType::f32, "grad"));
        const ops::PlaneRasterGrads grads{{g[0], false}, {g[1], false}, {g[2], false},
                                          {g[3], false}, {g[4], false}, {g[5], false}};
        bwd = time_profiled(ctx, o.repeats, [&] {
          vk::Recorder rec(ctx);
          ops::plane_raster_backward(rec, cam, pl, grad, grads, ro);
          rec.submit_and_wait();
        });
      }
      const PeerRasterProblem problem{V,
                                      h,
                                      w,
                                      P,
                                      K,
                                      &s.intrinsics,
                                      &s.poses,
                                      &s.normals,
                                      &s.offsets,
                                      &s.centres,
                                      &s.axes,
                                      &s.radii,
                                      &s.colours,
                                      ro.tau,
                                      ro.near,
                                      ro.parallel_eps,
                                      ro.background};
      const PeerRasterResult peer = cpu_raster(problem, o.repeats, o.peer_threads);
      const auto got = colour.download<float>();
      // Both are float; pixels where two hits nearly tie in depth may sort differently, so count the
      // pixels that differ by more than 1e-3 instead of a single maximum.
      int64_t mismatched = 0;
      for (size_t i = 0; i < got.size(); i += 3) {
        float d = 0;
        for (size_t j = 0; j < 3; ++j) d = std::max(d, std::abs(got[i + j] - peer.colour[i + j]));
        mismatched += d > 1e-3f;
      }
      const int64_t pixels = V * h * w;
      ok = ok && double(mismatched) <= 1e-4 * double(pixels) + 1;
      const double peer_ms = median(peer.forward_seconds) * 1e3;
      out << fmt("  %6.0f", double(planes)) << fmt(" %4.0f", double(w)) << "x" << fmt("%-3.0f", double(h))
          << " |" << fmt("%8.2f", fwd.gpu_ms) << fmt("%9.2f", fwd.flops / (fwd.gpu_ms * 1e6))
          << fmt("%6.2f", fwd.bytes / (fwd.gpu_ms * 1e6)) << " |" << fmt("%13.2f", peer_ms)
          << fmt("%7.2f", peer_ms / fwd.gpu_ms) << " |";
      if (o.backward)
        out << fmt("%8.2f", bwd.gpu_ms) << fmt("%9.2f", bwd.flops / (bwd.gpu_ms * 1e6))
            << fmt("%6.2f", bwd.bytes / (bwd.gpu_ms * 1e6));
      else
        out << "       -        -     -";
      out << " | " << mismatched << " of " << pixels << "\n";
      if (o.backward) {
        // Summed per dispatch name (the backward runs pass 1 and 2 once per chunk).
        std::vector<std::pair<std::string, double>> by_name;
        for (const auto& [name, ms] : bwd.last) {
          auto it =
              std::find_if(by_name.begin(), by_name.end(), [&](const auto& e) { return e.first == name; });
          if (it == by_name.end())
            by_name.emplace_back(name, ms);
          else
            it->second += ms;
        }
        out << "                  backward, last repeat (ms):";
        for (const auto& [name, ms] : by_name) out << " " << name << " " << fmt("%.2f", ms);
        out << "\n";
      }
    }
  }
  out << "  ms = summed kernel time (median); ratio = CPU peer ms / shader forward ms (> 1: the shader is "
         "faster);"
         " FLOPs and bytes as the op declares them (only the scene-independent part: the hit"
         " and cull tests, the inputs and outputs; covering hits and the backward's records are not "
         "counted)\n";
  return ok ? 0 : 1;
}

}  // namespace uniplane::bench
