#include "tests/reference/attention.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace uniplane::ref {

namespace {

bool bit(const AttentionShape& s, const std::vector<uint32_t>& mask, int64_t i, int64_t j) {
  const int64_t words = (s.nk + 31) / 32;
  return (mask[size_t(i * words + j / 32)] >> (j % 32)) & 1u;
}

// p (nk) of query i, head h: softmax of the scaled scores over the attended keys (0 elsewhere); lse too.
std::vector<double> probabilities(const AttentionShape& s, const std::vector<double>& q,
                                  const std::vector<double>& k, const std::vector<uint32_t>& mask,
                                  double scale, int64_t i, int64_t h, double& lse) {
  const int64_t c = s.heads * s.d;
  std::vector<double> sc(size_t(s.nk), -std::numeric_limits<double>::infinity());
  double big = -std::numeric_limits<double>::infinity();
  for (int64_t j = 0; j < s.nk; ++j) {
    if (!attends(s, mask, i, j)) continue;
    double dot = 0;
    for (int64_t x = 0; x < s.d; ++x) dot += q[size_t(i * c + h * s.d + x)] * k[size_t(j * c + h * s.d + x)];
    sc[size_t(j)] = scale * dot;
    big = std::max(big, sc[size_t(j)]);
  }
  double sum = 0;
  for (double& x : sc) sum += (x = std::isinf(x) ? 0.0 : std::exp(x - big));
  for (double& x : sc) x /= sum;
  lse = big + std::log(sum);
  return sc;
}

}  // namespace

bool attends(const AttentionShape& s, const std::vector<uint32_t>& mask, int64_t i, int64_t j) {
  if (mask.empty()) return true;
  for (int64_t x = 0; x < s.nk; ++x)
    if (bit(s, mask, i, x)) return bit(s, mask, i, j);
  return true;  // an empty row attends every key
}

std::vector<double> attention(const AttentionShape& s, const std::vector<double>& q,
                              const std::vector<double>& k, const std::vector<double>& v,
                              const std::vector<uint32_t>& mask, double scale, std::vector<double>* lse) {
  const int64_t c = s.heads * s.d;
  std::vector<double> out(size_t(s.nq * c), 0.0);
  if (lse) lse->assign(size_t(s.heads * s.nq), 0.0);
  for (int64_t h = 0; h < s.heads; ++h)
    for (int64_t i = 0; i < s.nq; ++i) {
      double l = 0;
      const auto p = probabilities(s, q, k, mask, scale, i, h, l);
      if (lse) (*lse)[size_t(h * s.nq + i)] = l;
      for (int64_t j = 0; j < s.nk; ++j)
        for (int64_t x = 0; x < s.d; ++x)
          out[size_t(i * c + h * s.d + x)] += p[size_t(j)] * v[size_t(j * c + h * s.d + x)];
    }
  return out;
}

AttentionGradsRef attention_backward(const AttentionShape& s, const std::vector<double>& q,
                                     const std::vector<double>& k, const std::vector<double>& v,
                                     const std::vector<uint32_t>& mask, double scale,
                                     const std::vector<double>& dout) {
  const int64_t c = s.heads * s.d;
  AttentionGradsRef g{std::vector<double>(q.size(), 0.0), std::vector<double>(k.size(), 0.0),
                      std::vector<double>(v.size(), 0.0)};
  for (int64_t h = 0; h < s.heads; ++h)
    for (int64_t i = 0; i < s.nq; ++i) {
      double l = 0;
      const auto p = probabilities(s, q, k, mask, scale, i, h, l);
      std::vector<double> dp(size_t(s.nk), 0.0);
      double delta = 0;
      for (int64_t j = 0; j < s.nk; ++j) {
        for (int64_t x = 0; x < s.d; ++x)
          dp[size_t(j)] += dout[size_t(i * c + h * s.d + x)] * v[size_t(j * c + h * s.d + x)];
        delta += p[size_t(j)] * dp[size_t(j)];
      }
      for (int64_t j = 0; j < s.nk; ++j) {
        const double ds = p[size_t(j)] * (dp[size_t(j)] - delta) * scale;
        for (int64_t x = 0; x < s.d; ++x) {
          const size_t qi = size_t(i * c + h * s.d + x), kj = size_t(j * c + h * s.d + x);
          g.dq[qi] += ds * k[kj];
          g.dk[kj] += ds * q[qi];
          g.dv[kj] += p[size_t(j)] * dout[qi];
        }
      }
    }
  return g;
}

std::vector<uint32_t> attention_mask_from_logits(int64_t nq, int64_t nk, const std::vector<double>& logits,
                                                 double threshold) {
  const int64_t words = (nk + 31) / 32;
  std::vector<uint32_t> bits(size_t(nq * words), 0u);
  for (int64_t i = 0; i < nq; ++i)
    for (int64_t j = 0; j < nk; ++j)
      if (logits[size_t(i * nk + j)] >= threshold) bits[size_t(i * words + j / 32)] |= 1u << (j % 32);
  return bits;
}

}  // namespace uniplane::ref
