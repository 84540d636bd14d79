#include "tests/reference/plane_decoder.h"

#include <Eigen/Core>

#include <cmath>

namespace uniplane::ref {

namespace {

using Mat = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Mat matrix(const std::vector<double>& v, int64_t rows, int64_t cols) {
  return Eigen::Map<const Mat>(v.data(), rows, cols);
}

std::vector<double> flat(const Mat& m) {
  return {m.data(), m.data() + m.size()};
}

struct Params {
  const ParamValues& p;
  const std::vector<double>& at(const std::string& name) const { return p.at(name); }
  // x W^T + b for the Linear under `name`.
  Mat linear(const Mat& x, const std::string& name, bool relu = false) const {
    const auto& w = at(name + ".weight");
    const auto& b = at(name + ".bias");
    const int64_t out = int64_t(b.size()), in = int64_t(w.size()) / out;
    Mat y = x * matrix(w, out, in).transpose();
    y.rowwise() += Eigen::Map<const Eigen::RowVectorXd>(b.data(), out);
    if (relu) y = y.cwiseMax(0.0);
    return y;
  }
  Mat layer_norm(const Mat& x, const std::string& name, double eps) const {
    const auto& g = at(name + ".weight");
    const auto& b = at(name + ".bias");
    Mat y(x.rows(), x.cols());
    for (Eigen::Index r = 0; r < x.rows(); ++r) {
      const double mean = x.row(r).mean();
      const double var = (x.row(r).array() - mean).square().mean();
      for (Eigen::Index c = 0; c < x.cols(); ++c)
        y(r, c) = (x(r, c) - mean) / std::sqrt(var + eps) * g[size_t(c)] + b[size_t(c)];
    }
    return y;
  }
};

// Multi-head attention of projected q (Nq, C), k, v (Nk, C); allow (Nq x Nk) or empty (all keys).
Mat attention(const Mat& q, const Mat& k, const Mat& v, int64_t heads, const std::vector<bool>& allow) {
  const int64_t c = q.cols(), d = c / heads, nq = q.rows(), nk = k.rows();
  Mat out = Mat::Zero(nq, c);
  const double scale = 1.0 / std::sqrt(double(d));
  for (int64_t h = 0; h < heads; ++h) {
    const Mat s = q.middleCols(h * d, d) * k.middleCols(h * d, d).transpose() * scale;
    for (int64_t i = 0; i < nq; ++i) {
      double m = -1e300;
      for (int64_t j = 0; j < nk; ++j)
        if (allow.empty() || allow[size_t(i * nk + j)]) m = std::max(m, s(i, j));
      Eigen::RowVectorXd p = Eigen::RowVectorXd::Zero(nk);
      for (int64_t j = 0; j < nk; ++j)
        if (allow.empty() || allow[size_t(i * nk + j)]) p(j) = std::exp(s(i, j) - m);
      p /= p.sum();
      out.row(i).segment(h * d, d) = p * v.middleCols(h * d, d);
    }
  }
  return out;
}

Mat multihead(const Params& P, const std::string& name, const Mat& q, const Mat& k, const Mat& v,
              int64_t heads, const std::vector<bool>& allow) {
  const Mat a = attention(P.linear(q, name + ".q_proj"), P.linear(k, name + ".k_proj"),
                          P.linear(v, name + ".v_proj"), heads, allow);
  return P.linear(a, name + ".out_proj");
}

}  // namespace

PlaneDecoderRef plane_decoder(const PlaneDecoderShapeRef& s, const ParamValues& params,
                              const std::vector<double>& xi_v, int64_t nv,
                              const std::vector<int32_t>& key_rows, const std::vector<double>& key_pos,
                              const std::vector<double>& track, int64_t nt) {
  const Params P{params};
  const int64_t h = s.hidden, cx = s.embedding_channels, nk = int64_t(key_rows.size()), nq = nt + s.queries;
  const Mat xi = matrix(xi_v, nv, cx);
  Mat xi_keys(nk, cx);
  for (int64_t k = 0; k < nk; ++k) xi_keys.row(k) = xi.row(key_rows[size_t(k)]);
  const Mat memory = cx == h ? xi_keys : P.linear(xi_keys, "input_proj");
  const Mat key_in = memory + matrix(key_pos, nk, h);

  Mat tgt(nq, h), query_pos = Mat::Zero(nq, h);
  if (nt > 0) tgt.topRows(nt) = matrix(track, nt, h);
  tgt.bottomRows(s.queries) = matrix(P.at("query_feat.weight"), s.queries, h);
  query_pos.bottomRows(s.queries) = matrix(P.at("query_embed.weight"), s.queries, h);

  PlaneDecoderRef out;
  std::vector<bool> allow;
  const auto heads = [&](const Mat& x, bool next_mask) {
    const Mat y = P.layer_norm(x, "decoder_norm", s.eps);
    out.queries = flat(y);
    const Mat e = P.linear(P.linear(P.linear(y, "mask_embed.layers.0", true), "mask_embed.layers.1", true),
                           "mask_embed.layers.2");
    out.predictions.push_back({flat(P.linear(y, "class_embed")), flat(e * xi.transpose())});
    allow.clear();
    if (!next_mask) return;
    const Mat key_logits = e * xi_keys.transpose();
    allow.assign(size_t(nq * nk), false);
    for (int64_t i = 0; i < nq; ++i) {
      bool any = false;
      for (int64_t k = 0; k < nk; ++k) {
        out.min_key_logit_margin = std::min(out.min_key_logit_margin, std::abs(key_logits(i, k)));
        any |= allow[size_t(i * nk + k)] = key_logits(i, k) >= 0;
      }
      if (!any)  // Mask2Former: a query that would see no key sees every key
        for (int64_t k = 0; k < nk; ++k) allow[size_t(i * nk + k)] = true;
    }
  };
  heads(tgt, s.masked_attention);
  for (int64_t l = 0; l < s.layers; ++l) {
    const std::string ls = std::to_string(l);
    const std::string cross = "transformer_cross_attention_layers." + ls;
    out.attended.push_back(allow.empty() ? std::vector<bool>(size_t(nq * nk), true) : allow);
    tgt = P.layer_norm(
        tgt + multihead(P, cross + ".multihead_attn", tgt + query_pos, key_in, memory, s.heads, allow),
        cross + ".norm", s.eps);
    const std::string self = "transformer_self_attention_layers." + ls;
    const Mat qk = tgt + query_pos;
    tgt = P.layer_norm(tgt + multihead(P, self + ".self_attn", qk, qk, tgt, s.heads, {}), self + ".norm",
                       s.eps);
    const std::string ffn = "transformer_ffn_layers." + ls;
    tgt = P.layer_norm(tgt + P.linear(P.linear(tgt, ffn + ".linear1", true), ffn + ".linear2"), ffn + ".norm",
                       s.eps);
    heads(tgt, s.masked_attention && l + 1 < s.layers);
  }
  return out;
}

}  // namespace uniplane::ref
