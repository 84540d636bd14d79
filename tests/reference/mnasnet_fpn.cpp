#include "tests/reference/mnasnet_fpn.h"

#include <stdexcept>

#include "tests/reference/batch_norm.h"
#include "tests/reference/conv2d.h"

namespace uniplane::ref {

namespace {

struct Map {
  std::vector<double> v;
  int64_t h, w, c;
};

const std::vector<double>& param(const std::map<std::string, std::vector<double>>& p,
                                 const std::string& name) {
  const auto it = p.find(name);
  if (it == p.end()) throw std::runtime_error("reference backbone: no parameter " + name);
  return it->second;
}

Map conv(const std::map<std::string, std::vector<double>>& p, const std::string& name, const Map& x,
         int64_t n, int64_t cout, int64_t k, int64_t stride, bool depthwise, bool bias, ops::Activation act) {
  Conv2dShape s;
  s.n = n;
  s.h = x.h;
  s.w = x.w;
  s.cin = x.c;
  s.cout = cout;
  s.k = k;
  s.stride = stride;
  s.pad = k / 2;
  s.groups = depthwise ? x.c : 1;
  s.act = act;
  const std::vector<double> none;
  return {conv2d(s, x.v, param(p, name + ".weight"), bias ? param(p, name + ".bias") : none), s.ho(), s.wo(),
          cout};
}

struct Norms {
  bool training;
  std::map<std::string, BatchStats>* stats;
};

// conv (no bias) -> batch norm `bn` -> ReLU when relu.
Map conv_bn(const std::map<std::string, std::vector<double>>& p, const std::string& name,
            const std::string& bn, const Map& x, int64_t n, int64_t cout, int64_t k, int64_t stride,
            bool depthwise, bool relu, const Norms& norms) {
  Map h = conv(p, name, x, n, cout, k, stride, depthwise, false, ops::Activation::none);
  const int64_t m = n * h.h * h.w;
  const double eps = 1e-5;
  if (norms.training) {
    BatchNormForward f =
        batch_norm_train(h.v, m, cout, param(p, bn + ".weight"), param(p, bn + ".bias"), eps);
    h.v = std::move(f.y);
    if (norms.stats) (*norms.stats)[bn] = {std::move(f.mean), std::move(f.var), m};
  } else {
    h.v = batch_norm_eval(h.v, m, cout, param(p, bn + ".weight"), param(p, bn + ".bias"),
                          param(p, bn + ".running_mean"), param(p, bn + ".running_var"), eps);
  }
  if (relu)
    for (double& v : h.v) v = v > 0 ? v : 0;
  return h;
}

Map inverted_residual(const std::map<std::string, std::vector<double>>& p, const std::string& name,
                      const Map& x, int64_t n, int64_t cout, int64_t k, int64_t stride, int64_t expansion,
                      const Norms& norms) {
  const std::string l = name + ".layers.";
  Map h = conv_bn(p, l + "0", l + "1", x, n, x.c * expansion, 1, 1, false, true, norms);
  h = conv_bn(p, l + "3", l + "4", h, n, h.c, k, stride, true, true, norms);
  h = conv_bn(p, l + "6", l + "7", h, n, cout, 1, 1, false, false, norms);
  if (stride == 1 && x.c == cout)
    for (size_t i = 0; i < h.v.size(); ++i) h.v[i] += x.v[i];
  return h;
}

// up2(x) + skip.
Map upsample_add(const Map& x, const Map& skip, int64_t n) {
  Map y = skip;
  for (int64_t b = 0; b < n; ++b)
    for (int64_t i = 0; i < y.h; ++i)
      for (int64_t j = 0; j < y.w; ++j)
        for (int64_t c = 0; c < y.c; ++c)
          y.v[size_t(((b * y.h + i) * y.w + j) * y.c + c)] +=
              x.v[size_t(((b * x.h + i / 2) * x.w + j / 2) * x.c + c)];
  return y;
}

FpnMaps maps(const Map& m) {
  return {m.v, m.h, m.w, m.c};
}

}  // namespace

MnasFpnResult mnasnet_fpn(const backbone::MnasFpnConfig& config,
                          const std::map<std::string, std::vector<double>>& p, const std::vector<double>& x,
                          int64_t n, bool training, std::map<std::string, BatchStats>* batch_stats) {
  const auto d = config.depths();
  const auto none = ops::Activation::none;
  const Norms norms{training, batch_stats};
  Map h{x, config.height, config.width, 3};
  h = conv_bn(p, "conv0.0", "conv0.1", h, n, d[0], 3, 2, false, true, norms);
  h = conv_bn(p, "conv0.3", "conv0.4", h, n, d[0], 3, 1, true, true, norms);
  h = conv_bn(p, "conv0.6", "conv0.7", h, n, d[1], 1, 1, false, false, norms);
  const struct {
    const char* name;
    int64_t cout, k, expansion;
  } stacks[3] = {{"conv0.8", d[2], 3, 3}, {"conv1", d[3], 5, 3}, {"conv2", d[4], 5, 6}};
  Map level[3];
  for (int s = 0; s < 3; ++s) {
    for (int b = 0; b < 3; ++b)
      h = inverted_residual(p, std::string(stacks[s].name) + "." + std::to_string(b), h, n, stacks[s].cout,
                            stacks[s].k, b == 0 ? 2 : 1, stacks[s].expansion, norms);
    level[s] = h;
  }
  MnasFpnResult r;
  r.coarse = maps(conv(p, "out1", level[2], n, d[4], 1, 1, false, false, none));
  Map t = upsample_add(level[2], conv(p, "inner1", level[1], n, d[4], 1, 1, false, true, none), n);
  r.mid = maps(conv(p, "out2", t, n, d[3], 3, 1, false, false, none));
  t = upsample_add(t, conv(p, "inner2", level[0], n, d[4], 1, 1, false, true, none), n);
  r.fine = maps(conv(p, "out3", t, n, d[2], 3, 1, false, false, none));
  return r;
}

}  // namespace uniplane::ref
