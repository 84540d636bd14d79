#include "tests/reference/sparse_unet.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

#include "tests/reference/group_norm.h"
#include "tests/reference/linear.h"
#include "tests/reference/sparse_conv.h"

namespace uniplane::ref {

namespace {

struct Net {
  const SparseUNetShapeRef& s;
  const ParamValues& p;
  const std::string& prefix;

  const std::vector<double>& at(const std::string& name) const {
    const auto it = p.find(prefix + name);
    if (it == p.end()) throw std::runtime_error("reference sparse U-Net: no parameter " + prefix + name);
    return it->second;
  }
  std::vector<double> conv(const std::string& name, const std::vector<double>& x, const PlainKernelMap& m,
                           int64_t cin, int64_t cout) const {
    return sparse_conv({m.n_in, m.n_out, cin, cout, m.kernel_volume}, x, at(name + ".kernel"), {}, m.nbr,
                       ops::Activation::none);
  }
  std::vector<double> norm(const std::string& name, const std::vector<double>& x, int64_t c) const {
    return group_norm(x, int64_t(x.size()) / c, c, s.groups, at(name + ".weight"), at(name + ".bias"), s.eps);
  }
  static std::vector<double> relu(std::vector<double> x) {
    for (double& v : x) v = std::max(v, 0.0);
    return x;
  }
  std::vector<double> block(const std::string& name, const std::vector<double>& x, const PlainKernelMap& m,
                            int64_t cin, int64_t cout) const {
    return relu(norm(name + ".1", conv(name + ".0", x, m, cin, cout), cout));
  }
  // relu(norm(x W^T + b)): SPVCNN's point transform.
  std::vector<double> point_transform(const std::string& name, const std::vector<double>& x, int64_t cin,
                                      int64_t cout) const {
    const auto h = linear(x, int64_t(x.size()) / cin, at(name + ".0.weight"), at(name + ".0.bias"), cin, cout,
                          ops::Activation::none);
    return relu(norm(name + ".1", h, cout));
  }
  std::vector<double> res(const std::string& name, const std::vector<double>& x, const PlainKernelMap& subm,
                          int64_t cin, int64_t cout) const {
    const auto h = relu(norm(name + ".net.1", conv(name + ".net.0", x, subm, cin, cout), cout));
    auto y = norm(name + ".net.4", conv(name + ".net.3", h, subm, cout, cout), cout);
    std::vector<double> shortcut = x;
    if (cin != cout) {
      PlainKernelMap id{1, subm.n_out, subm.n_out, std::vector<int32_t>(size_t(subm.n_out))};
      std::iota(id.nbr.begin(), id.nbr.end(), 0);
      shortcut = norm(name + ".downsample.1", conv(name + ".downsample.0", x, id, cin, cout), cout);
    }
    for (size_t i = 0; i < y.size(); ++i) y[i] += shortcut[i];
    return relu(y);
  }
};

std::vector<double> concat(const std::vector<double>& a, int64_t ca, const std::vector<double>& b,
                           int64_t cb) {
  const int64_t rows = int64_t(a.size()) / ca;
  std::vector<double> y;
  y.reserve(a.size() + b.size());
  for (int64_t i = 0; i < rows; ++i) {
    y.insert(y.end(), a.begin() + i * ca, a.begin() + (i + 1) * ca);
    y.insert(y.end(), b.begin() + i * cb, b.begin() + (i + 1) * cb);
  }
  return y;
}

}  // namespace

std::vector<double> sparse_unet(const SparseUNetShapeRef& s, const ParamValues& params,
                                const std::string& prefix, const SparseUNetMapsRef& m,
                                const std::vector<double>& x) {
  const Net net{s, params, prefix};
  const auto& c = s.c;
  const auto x0 = net.block("stem", x, m.subm[0], s.in_channels, c[0]);
  auto x1 = net.block("stage1.0.net", x0, m.down[0], c[0], c[0]);
  x1 = net.res("stage1.1", x1, m.subm[1], c[0], c[1]);
  x1 = net.res("stage1.2", x1, m.subm[1], c[1], c[1]);
  auto x2 = net.block("stage2.0.net", x1, m.down[1], c[1], c[1]);
  x2 = net.res("stage2.1", x2, m.subm[2], c[1], c[2]);
  x2 = net.res("stage2.2", x2, m.subm[2], c[2], c[2]);
  std::vector<double> z1;
  if (s.point_branch) {
    z1 = devoxelize(m.points, x2, c[2]);
    const auto t = net.point_transform("point_transforms.0", x0, c[0], c[2]);
    for (size_t i = 0; i < z1.size(); ++i) z1[i] += t[i];
    x2 = voxelize_mean(m.points, z1, c[2]);
  }
  auto y3 = net.block("up1.0.net", x2, m.up[1], c[2], c[3]);
  y3 = concat(y3, c[3], x1, c[1]);
  y3 = net.res("up1.1.0", y3, m.subm[1], c[3] + c[1], c[3]);
  y3 = net.res("up1.1.1", y3, m.subm[1], c[3], c[3]);
  auto y4 = net.block("up2.0.net", y3, m.up[0], c[3], c[4]);
  y4 = concat(y4, c[4], x0, c[0]);
  y4 = net.res("up2.1.0", y4, m.subm[0], c[4] + c[0], c[4]);
  y4 = net.res("up2.1.1", y4, m.subm[0], c[4], c[4]);
  if (s.point_branch) {
    const auto t = net.point_transform("point_transforms.1", z1, c[2], c[4]);
    for (size_t i = 0; i < y4.size(); ++i) y4[i] += t[i];
  }
  return y4;
}

}  // namespace uniplane::ref
