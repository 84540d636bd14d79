#include "host/training/match_cost.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <string>

#include "engine/nn/rng.h"
#include "engine/util/error.h"

namespace uniplane::host::training {
namespace {

// softplus(x) = log(1 + exp(x)) (the BCE of logit x against t = 0) and σ(x), from one exp and one log1p,
// without overflow.
struct SoftplusSigmoid {
  double softplus, sigmoid;
};
SoftplusSigmoid softplus_sigmoid(double x) {
  const double e = std::exp(-std::abs(x));
  return {std::max(x, 0.0) + std::log1p(e), x >= 0 ? 1.0 / (1.0 + e) : e / (1.0 + e)};
}

void check_inputs(const MatchInputs& in, const char* call) {
  const std::string name(call);
  if (in.num_queries < 0 || in.num_voxels < 0 || in.num_gt < 0) {
    throw Error(name + ": num_queries, num_voxels and num_gt must be >= 0 (got " +
                std::to_string(in.num_queries) + ", " + std::to_string(in.num_voxels) + ", " +
                std::to_string(in.num_gt) + ")");
  }
  const size_t nq = size_t(in.num_queries), nv = size_t(in.num_voxels);
  if (in.class_logits.size() != nq * 2) {
    throw Error(name + ": class_logits has " + std::to_string(in.class_logits.size()) + " values, " +
                std::to_string(nq) + " x 2 expected");
  }
  if (in.mask_logits.size() != nq * nv) {
    throw Error(name + ": mask_logits has " + std::to_string(in.mask_logits.size()) + " values, " +
                std::to_string(nq) + " x " + std::to_string(nv) + " expected");
  }
  if (in.gt_plane.size() != nv) {
    throw Error(name + ": gt_plane has " + std::to_string(in.gt_plane.size()) + " values, " +
                std::to_string(nv) + " (one per voxel) expected");
  }
  for (size_t i = 0; i < nv; ++i) {
    if (in.gt_plane[i] < -1 || in.gt_plane[i] >= in.num_gt) {
      throw Error(name + ": gt_plane[" + std::to_string(i) + "] = " + std::to_string(in.gt_plane[i]) +
                  " is outside -1 .. " + std::to_string(in.num_gt - 1) + " (num_gt - 1)");
    }
  }
  for (size_t i = 0; i < nq * 2; ++i) {
    if (!std::isfinite(in.class_logits[i])) {
      throw Error(name + ": class logit " + std::to_string(i % 2) + " of query " + std::to_string(i / 2) +
                  " is not finite");
    }
  }
}

void check_options(const MatchCostOptions& o, const char* call) {
  const std::string name(call);
  for (double w : {o.class_weight, o.mask_weight, o.dice_weight}) {
    if (!std::isfinite(w)) throw Error(name + ": the cost weights must be finite");
  }
  if (o.num_samples < 1) {
    throw Error(name + ": num_samples must be >= 1 (got " + std::to_string(o.num_samples) + ")");
  }
}

}  // namespace

std::vector<int32_t> sample_voxels(int num_voxels, int count, uint64_t seed) {
  if (num_voxels < 0 || count < 0) {
    throw Error("sample_voxels: num_voxels and count must be >= 0 (got " + std::to_string(num_voxels) + ", " +
                std::to_string(count) + ")");
  }
  std::vector<int32_t> idx(static_cast<size_t>(num_voxels));
  std::iota(idx.begin(), idx.end(), 0);
  if (count >= num_voxels) return idx;
  // Partial Fisher–Yates: the first count entries are a uniform sample without replacement.
  nn::Rng rng(seed, "sample_voxels");
  for (int k = 0; k < count; ++k) {
    const int j = k + int(rng.below(uint64_t(num_voxels - k)));
    std::swap(idx[size_t(k)], idx[size_t(j)]);
  }
  idx.resize(size_t(count));
  std::sort(idx.begin(), idx.end());
  return idx;
}

std::vector<double> match_cost_on_samples(const MatchInputs& in, std::span<const int32_t> samples,
                                          const MatchCostOptions& options) {
  check_inputs(in, "match_cost");
  check_options(options, "match_cost");
  const int nq = in.num_queries, ngt = in.num_gt, nv = in.num_voxels;
  std::vector<double> cost(size_t(nq) * size_t(ngt), 0.0);
  if (nq == 0 || ngt == 0) return cost;
  if (samples.empty()) throw Error("match_cost: the voxel sample is empty (the fragment has no voxels?)");
  for (size_t s = 0; s < samples.size(); ++s) {
    if (samples[s] < 0 || samples[s] >= nv) {
      throw Error("match_cost: sample " + std::to_string(s) + " is voxel " + std::to_string(samples[s]) +
                  ", outside 0 .. " + std::to_string(nv - 1));
    }
  }

  // Σ_S t per GT plane.
  std::vector<double> gt_count(static_cast<size_t>(ngt), 0.0);
  for (int32_t v : samples) {
    if (in.gt_plane[size_t(v)] >= 0) gt_count[size_t(in.gt_plane[size_t(v)])] += 1.0;
  }
  const double inv_n = 1.0 / double(samples.size());
  // Per GT plane, for one query: Σ_{t=1} (softplus(−x) − softplus(x)) = Σ_{t=1} −x, and Σ_{t=1} σ(x).
  std::vector<double> bce_delta(static_cast<size_t>(ngt)), sig_in(static_cast<size_t>(ngt));
  for (int q = 0; q < nq; ++q) {
    const double l0 = in.class_logits[size_t(q) * 2], l1 = in.class_logits[size_t(q) * 2 + 1];
    const double p_plane = 1.0 / (1.0 + std::exp(l1 - l0));
    std::fill(bce_delta.begin(), bce_delta.end(), 0.0);
    std::fill(sig_in.begin(), sig_in.end(), 0.0);
    double neg_sum = 0, sig_sum = 0;
    const float* row = in.mask_logits.data() + size_t(q) * size_t(nv);
    for (int32_t v : samples) {
      const double x = row[size_t(v)];
      if (!std::isfinite(x)) {
        throw Error("match_cost: mask logit of query " + std::to_string(q) + " at voxel " +
                    std::to_string(v) + " is not finite");
      }
      const SoftplusSigmoid f = softplus_sigmoid(x);
      neg_sum += f.softplus;
      sig_sum += f.sigmoid;
      const int32_t g = in.gt_plane[size_t(v)];
      if (g >= 0) {
        bce_delta[size_t(g)] -= x;  // BCE against t = 1 instead: softplus(−x) = softplus(x) − x
        sig_in[size_t(g)] += f.sigmoid;
      }
    }
    for (int g = 0; g < ngt; ++g) {
      const double bce = (neg_sum + bce_delta[size_t(g)]) * inv_n;
      const double dice = 1.0 - (2.0 * sig_in[size_t(g)] + 1.0) / (sig_sum + gt_count[size_t(g)] + 1.0);
      cost[size_t(q) * ngt + g] =
          options.class_weight * -p_plane + options.mask_weight * bce + options.dice_weight * dice;
    }
  }
  return cost;
}

std::vector<double> match_cost(const MatchInputs& in, const MatchCostOptions& options) {
  check_options(options, "match_cost");
  if (in.num_voxels == 0 && in.num_queries > 0 && in.num_gt > 0) {
    throw Error("match_cost: the fragment has no voxels but " + std::to_string(in.num_gt) +
                " GT planes; there is nothing to compare the masks on");
  }
  const std::vector<int32_t> samples =
      sample_voxels(std::max(in.num_voxels, 0), options.num_samples, options.seed);
  return match_cost_on_samples(in, samples, options);
}

}  // namespace uniplane::host::training
