// Hungarian matching for training (host/training): the rectangular assignment solver against brute force
// over all injective assignments (random, tied and forbidden costs, both orientations, sizes 1..7), its
// dual certificate on a 300 x 300 problem, its errors; the Mask2Former matching cost against a direct
// double evaluation of the formulas; the voxel sample; and the matcher with forced and excluded queries.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numeric>
#include <string>
#include <vector>

#include "engine/nn/rng.h"
#include "engine/util/error.h"
#include "host/training/hungarian.h"
#include "host/training/match_cost.h"
#include "host/training/matcher.h"

namespace uniplane {
namespace {

using host::training::Assignment;
using host::training::solve_assignment;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Least total cost over all assignments of min(rows, cols) distinct pairs; +inf when none is finite.
double brute_force_cost(const std::vector<double>& cost, int rows, int cols) {
  const bool t = rows > cols;
  const int nr = t ? cols : rows, nc = t ? rows : cols;
  auto at = [&](int r, int c) { return t ? cost[size_t(c) * cols + r] : cost[size_t(r) * cols + c]; };
  std::vector<char> used(size_t(nc), 0);
  double best = kInf;
  auto rec = [&](auto&& self, int r, double acc) -> void {
    if (acc >= best) return;  // costs are >= 0 in these tests
    if (r == nr) {
      best = acc;
      return;
    }
    for (int c = 0; c < nc; ++c) {
      if (used[size_t(c)] || at(r, c) == kInf) continue;
      used[size_t(c)] = 1;
      self(self, r + 1, acc + at(r, c));
      used[size_t(c)] = 0;
    }
  };
  rec(rec, 0, 0.0);
  return best;
}

// A valid assignment of min(rows, cols) pairs at finite cost, its cost the sum of its entries, and its
// potentials a dual certificate of optimality (feasible, and their sum equal to the cost).
void expect_valid_and_certified(const std::vector<double>& cost, int rows, int cols, const Assignment& a,
                                double tol, const std::string& what) {
  ASSERT_EQ(a.col_of_row.size(), size_t(rows)) << what;
  ASSERT_EQ(a.row_of_col.size(), size_t(cols)) << what;
  int pairs = 0;
  double sum = 0;
  for (int r = 0; r < rows; ++r) {
    const int c = a.col_of_row[size_t(r)];
    if (c < 0) continue;
    ASSERT_LT(c, cols) << what;
    ASSERT_EQ(a.row_of_col[size_t(c)], r) << what << ": row_of_col is not the inverse of col_of_row";
    ASSERT_NE(cost[size_t(r) * cols + c], kInf) << what << ": a forbidden pair was assigned";
    sum += cost[size_t(r) * cols + c];
    ++pairs;
  }
  for (int c = 0; c < cols; ++c) {
    const int r = a.row_of_col[size_t(c)];
    if (r >= 0) {
      ASSERT_EQ(a.col_of_row[size_t(r)], c) << what;
    }
  }
  EXPECT_EQ(pairs, std::min(rows, cols)) << what;
  EXPECT_NEAR(a.cost, sum, tol) << what;

  double dual = 0, worst_slack = 0;
  for (double u : a.row_potential) dual += u;
  for (double v : a.col_potential) dual += v;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      const double x = cost[size_t(r) * cols + c];
      if (x == kInf) continue;
      worst_slack = std::min(worst_slack, x - a.row_potential[size_t(r)] - a.col_potential[size_t(c)]);
    }
  }
  EXPECT_GE(worst_slack, -tol) << what << ": the potentials are not dual feasible";
  const auto& longer = rows <= cols ? a.col_potential : a.row_potential;
  for (double p : longer) EXPECT_LE(p, tol) << what << ": a potential of the longer side is > 0";
  EXPECT_NEAR(dual, a.cost, tol) << what << ": the dual objective differs from the primal cost";
}

enum class Kind { kUniform, kTies, kForbidden };

std::vector<double> random_costs(nn::Rng& rng, int rows, int cols, Kind kind) {
  std::vector<double> c(size_t(rows) * size_t(cols));
  for (double& x : c) {
    switch (kind) {
      case Kind::kUniform:
        x = rng.uniform(0.0, 10.0);
        break;
      case Kind::kTies:
        x = double(rng.below(3));
        break;  // 0, 1, 2: many optimal assignments
      case Kind::kForbidden:
        x = rng.uniform() < 0.45 ? kInf : double(rng.below(4));
        break;
    }
  }
  return c;
}

TEST(Hungarian, MatchesBruteForceOnRandomSquareAndRectangularMatrices) {
  int cases = 0, infeasible = 0, forbidden_feasible = 0;
  for (Kind kind : {Kind::kUniform, Kind::kTies, Kind::kForbidden}) {
    for (int rows = 1; rows <= 7; ++rows) {
      for (int cols = 1; cols <= 7; ++cols) {
        for (uint64_t seed = 0; seed < 4; ++seed) {
          nn::Rng rng(seed * 1000 + uint64_t(rows) * 10 + uint64_t(cols), "hungarian");
          const auto cost = random_costs(rng, rows, cols, kind);
          const std::string what = "kind " + std::to_string(int(kind)) + ", " + std::to_string(rows) + " x " +
                                   std::to_string(cols) + ", seed " + std::to_string(seed);
          const double best = brute_force_cost(cost, rows, cols);
          ++cases;
          if (best == kInf) {
            ++infeasible;
            EXPECT_THROW(solve_assignment(cost, rows, cols), Error) << what;
            continue;
          }
          if (kind == Kind::kForbidden) ++forbidden_feasible;
          const Assignment a = solve_assignment(cost, rows, cols);
          EXPECT_NEAR(a.cost, best, 1e-9) << what;
          expect_valid_and_certified(cost, rows, cols, a, 1e-9, what);
          // Deterministic: the same matrix gives the same answer.
          EXPECT_EQ(solve_assignment(cost, rows, cols).col_of_row, a.col_of_row) << what;
        }
      }
    }
  }
  EXPECT_EQ(cases, 588);
  // Both branches of the forbidden-entry cases are exercised.
  EXPECT_GE(infeasible, 10) << infeasible;
  EXPECT_GE(forbidden_feasible, 100) << forbidden_feasible;
}

TEST(Hungarian, TiesResolveToLowestIndices) {
  // All-equal costs: rows take the lowest free columns in order (the stated rule).
  const Assignment sq = solve_assignment(std::vector<double>(25, 1.5), 5, 5);
  EXPECT_EQ(sq.col_of_row, (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_DOUBLE_EQ(sq.cost, 7.5);
  const Assignment wide = solve_assignment(std::vector<double>(3 * 6, 0.0), 3, 6);
  EXPECT_EQ(wide.col_of_row, (std::vector<int>{0, 1, 2}));
  EXPECT_EQ(wide.row_of_col, (std::vector<int>{0, 1, 2, -1, -1, -1}));
  const Assignment tall = solve_assignment(std::vector<double>(6 * 3, 0.0), 6, 3);
  EXPECT_EQ(tall.col_of_row, (std::vector<int>{0, 1, 2, -1, -1, -1}));
  EXPECT_EQ(tall.row_of_col, (std::vector<int>{0, 1, 2}));
}

TEST(Hungarian, KnownRectangularOptimaInBothOrientations) {
  // 2 x 3: row 0 wants column 2, row 1 column 0; column 1 stays free.
  const std::vector<double> c = {4, 3, 1,  //
                                 2, 5, 6};
  const Assignment a = solve_assignment(c, 2, 3);
  EXPECT_EQ(a.col_of_row, (std::vector<int>{2, 0}));
  EXPECT_EQ(a.row_of_col, (std::vector<int>{1, -1, 0}));
  EXPECT_DOUBLE_EQ(a.cost, 3.0);
  // Its transpose: same pairs, the other way round.
  const std::vector<double> ct = {4, 2, 3, 5, 1, 6};
  const Assignment b = solve_assignment(ct, 3, 2);
  EXPECT_EQ(b.col_of_row, (std::vector<int>{1, -1, 0}));
  EXPECT_EQ(b.row_of_col, (std::vector<int>{2, 0}));
  EXPECT_DOUBLE_EQ(b.cost, 3.0);
  // Negative costs are fine.
  const Assignment n = solve_assignment(std::vector<double>{-1, -5, -2, -3}, 2, 2);
  EXPECT_EQ(n.col_of_row, (std::vector<int>{1, 0}));
  EXPECT_DOUBLE_EQ(n.cost, -7.0);
}

TEST(Hungarian, EmptyProblemsAreEmptyAssignments) {
  const Assignment a = solve_assignment({}, 0, 4);
  EXPECT_TRUE(a.col_of_row.empty());
  EXPECT_EQ(a.row_of_col, (std::vector<int>(4, -1)));
  EXPECT_EQ(a.cost, 0.0);
  const Assignment b = solve_assignment({}, 3, 0);
  EXPECT_EQ(b.col_of_row, (std::vector<int>(3, -1)));
}

std::string error_of(const std::vector<double>& cost, int rows, int cols) {
  try {
    solve_assignment(cost, rows, cols);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(Hungarian, RefusesNanMinusInfAndBadShapes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::string msg = error_of({1, 2, 3, 4, nan, 6}, 2, 3);
  EXPECT_NE(msg.find("cost(1, 1) is NaN"), std::string::npos) << msg;
  msg = error_of({1, -kInf, 3, 4}, 2, 2);
  EXPECT_NE(msg.find("cost(0, 1) is -inf"), std::string::npos) << msg;
  msg = error_of({1, 1e200, 3, 4}, 2, 2);
  EXPECT_NE(msg.find("cost(0, 1)"), std::string::npos) << msg;
  msg = error_of({1, 2, 3}, 2, 2);
  EXPECT_NE(msg.find("3 entries, 2 x 2 expected"), std::string::npos) << msg;
  EXPECT_THROW(solve_assignment({}, -1, 0), Error);
}

TEST(Hungarian, InfeasibleProblemsNameTheFailingRow) {
  // Row 2 has no allowed column.
  std::string msg = error_of({1, 2, 3, 4, 5, 6, kInf, kInf, kInf}, 3, 3);
  EXPECT_NE(msg.find("row 2 cannot be assigned"), std::string::npos) << msg;
  // Rows 0 and 1 both can only take column 0: row 1 is the first that fails.
  msg = error_of({1, kInf, kInf, 2, kInf, kInf, 3, 4, 5}, 3, 3);
  EXPECT_NE(msg.find("row 1 cannot be assigned at finite cost together with rows 0..0"), std::string::npos)
      << msg;
  // Tall (solved transposed): column 1 has no allowed row.
  msg = error_of({1, kInf, 2, kInf, 3, kInf, 4, kInf}, 4, 2);
  EXPECT_NE(msg.find("column 1 cannot be assigned"), std::string::npos) << msg;
  // A forbidden pair that can be avoided is avoided.
  const Assignment a = solve_assignment(std::vector<double>{kInf, 1, 1, kInf}, 2, 2);
  EXPECT_EQ(a.col_of_row, (std::vector<int>{1, 0}));
}

TEST(Hungarian, Large300x300IsOptimalByItsDualCertificate) {
  for (uint64_t seed : {7u, 8u}) {
    nn::Rng rng(seed, "hungarian-large");
    const int n = 300;
    std::vector<double> cost(size_t(n) * n);
    for (double& x : cost) x = seed == 7 ? rng.uniform(0.0, 1.0) : double(rng.below(20));  // 8: many ties
    const auto t0 = std::chrono::steady_clock::now();
    const Assignment a = solve_assignment(cost, n, n);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    expect_valid_and_certified(cost, n, n, a, 1e-8, "300 x 300, seed " + std::to_string(seed));
    // Second check, independent of the potentials: no exchange of two rows' columns lowers the cost.
    double best_gain = 0;
    for (int r = 0; r < n; ++r) {
      for (int s = r + 1; s < n; ++s) {
        const int cr = a.col_of_row[size_t(r)], cs = a.col_of_row[size_t(s)];
        const double gain = cost[size_t(r) * n + cr] + cost[size_t(s) * n + cs] - cost[size_t(r) * n + cs] -
                            cost[size_t(s) * n + cr];
        best_gain = std::max(best_gain, gain);
      }
    }
    EXPECT_LE(best_gain, 1e-9);
    EXPECT_LT(seconds, 5.0) << "300 x 300 should take milliseconds";
  }
  // Rectangular 120 x 300 and 300 x 120.
  nn::Rng rng(9, "hungarian-large");
  std::vector<double> cost(size_t(120) * 300);
  for (double& x : cost) x = rng.uniform(-1.0, 1.0);
  expect_valid_and_certified(cost, 120, 300, solve_assignment(cost, 120, 300), 1e-8, "120 x 300");
  std::vector<double> tall(cost.size());
  for (int r = 0; r < 120; ++r) {
    for (int c = 0; c < 300; ++c) tall[size_t(c) * 120 + r] = cost[size_t(r) * 300 + c];
  }
  const Assignment w = solve_assignment(cost, 120, 300), t = solve_assignment(tall, 300, 120);
  expect_valid_and_certified(tall, 300, 120, t, 1e-8, "300 x 120");
  EXPECT_NEAR(w.cost, t.cost, 1e-9);
}

// ---- matching cost ----

using host::training::match;
using host::training::match_cost;
using host::training::match_cost_on_samples;
using host::training::match_with_cost;
using host::training::MatchCostOptions;
using host::training::MatchInputs;
using host::training::MatchOptions;
using host::training::sample_voxels;

struct Fragment {
  int nq = 0, nv = 0, ngt = 0;
  std::vector<float> class_logits, mask_logits;
  std::vector<int32_t> gt;
  MatchInputs inputs() const {
    MatchInputs in;
    in.num_queries = nq;
    in.num_voxels = nv;
    in.num_gt = ngt;
    in.class_logits = class_logits;
    in.mask_logits = mask_logits;
    in.gt_plane = gt;
    return in;
  }
};

Fragment random_fragment(int nq, int nv, int ngt, uint64_t seed) {
  nn::Rng rng(seed, "match-cost");
  Fragment f;
  f.nq = nq;
  f.nv = nv;
  f.ngt = ngt;
  for (int i = 0; i < nq * 2; ++i) f.class_logits.push_back(float(rng.uniform(-3.0, 3.0)));
  for (int i = 0; i < nq * nv; ++i) f.mask_logits.push_back(float(rng.uniform(-4.0, 4.0)));
  for (int i = 0; i < nv; ++i) f.gt.push_back(int32_t(rng.below(uint64_t(ngt + 1))) - 1);
  return f;
}

// The formulas evaluated literally in double: softmax, log σ / log(1 − σ), and the dice sums.
std::vector<double> reference_cost(const Fragment& f, const std::vector<int32_t>& samples, double wc,
                                   double wm, double wd) {
  std::vector<double> out(size_t(f.nq) * f.ngt);
  for (int q = 0; q < f.nq; ++q) {
    const double e0 = std::exp(double(f.class_logits[size_t(q) * 2]));
    const double e1 = std::exp(double(f.class_logits[size_t(q) * 2 + 1]));
    const double p_plane = e0 / (e0 + e1);
    for (int g = 0; g < f.ngt; ++g) {
      double bce = 0, st = 0, s = 0, t = 0;
      for (int32_t v : samples) {
        const double x = f.mask_logits[size_t(q) * f.nv + v];
        const double sig = 1.0 / (1.0 + std::exp(-x));
        const double tv = f.gt[size_t(v)] == g ? 1.0 : 0.0;
        bce += -(tv * std::log(sig) + (1 - tv) * std::log(1 - sig));
        st += sig * tv;
        s += sig;
        t += tv;
      }
      bce /= double(samples.size());
      const double dice = 1 - (2 * st + 1) / (s + t + 1);
      out[size_t(q) * f.ngt + g] = wc * -p_plane + wm * bce + wd * dice;
    }
  }
  return out;
}

void expect_all_near(const std::vector<double>& got, const std::vector<double>& want, double tol,
                     const std::string& what) {
  ASSERT_EQ(got.size(), want.size()) << what;
  for (size_t i = 0; i < got.size(); ++i) EXPECT_NEAR(got[i], want[i], tol) << what << " entry " << i;
}

TEST(MatchCost, EachTermAndTheirSumMatchTheFormulas) {
  const double tol = 1e-12;  // both in double; only the summation order differs
  for (uint64_t seed : {1u, 2u, 3u}) {
    const Fragment f = random_fragment(7, 53, 5, seed);
    std::vector<int32_t> all(53);
    std::iota(all.begin(), all.end(), 0);
    MatchCostOptions o;
    o.num_samples = 1000;  // >= Nv: every voxel
    const std::string what = "seed " + std::to_string(seed);
    expect_all_near(match_cost(f.inputs(), o), reference_cost(f, all, 2, 5, 5), tol, what + " total");
    for (int term = 0; term < 3; ++term) {
      MatchCostOptions one = o;
      one.class_weight = term == 0;
      one.mask_weight = term == 1;
      one.dice_weight = term == 2;
      expect_all_near(match_cost(f.inputs(), one), reference_cost(f, all, term == 0, term == 1, term == 2),
                      tol, what + " term " + std::to_string(term));
    }
    // On a sample of 17 voxels (fewer than Nv): the same formulas over the sampled voxels only.
    o.num_samples = 17;
    o.seed = seed;
    const auto sample = sample_voxels(53, 17, seed);
    expect_all_near(match_cost(f.inputs(), o), reference_cost(f, sample, 2, 5, 5), tol, what + " sampled");
    // A sample with repeats weighs a repeated voxel twice.
    const std::vector<int32_t> repeats = {0, 0, 5, 52, 9, 9, 9};
    expect_all_near(match_cost_on_samples(f.inputs(), repeats, o), reference_cost(f, repeats, 2, 5, 5), tol,
                    what + " repeats");
  }
}

TEST(MatchCost, GtPlaneWithoutSampledVoxelsAndEmptyShapes) {
  Fragment f = random_fragment(3, 11, 4, 5);
  for (int32_t& g : f.gt) {
    if (g == 3) g = -1;  // plane 3 has no voxel: Σt = 0, still a defined cost
  }
  std::vector<int32_t> all(11);
  std::iota(all.begin(), all.end(), 0);
  expect_all_near(match_cost(f.inputs()), reference_cost(f, all, 2, 5, 5), 1e-12, "plane without voxels");
  Fragment none = random_fragment(4, 9, 0, 6);
  EXPECT_TRUE(match_cost(none.inputs()).empty());
}

TEST(MatchCost, ExtremeLogitsStayFiniteAndAccurate) {
  // Saturated logits: the direct log σ / log(1 − σ) would give log(0); the stable form stays finite and
  // accurate.
  Fragment f;
  f.nq = 1;
  f.nv = 2;
  f.ngt = 2;
  f.class_logits = {80.0f, -80.0f};  // p(plane) = 1
  f.mask_logits = {60.0f, -60.0f};
  f.gt = {0, 1};
  MatchCostOptions bce_only;
  bce_only.class_weight = 0;
  bce_only.mask_weight = 1;
  bce_only.dice_weight = 0;
  const auto bce = match_cost(f.inputs(), bce_only);
  // Both voxels right for plane 0: ~1e-26, resolved to the absolute accuracy of a sum of terms of size 60.
  EXPECT_NEAR(bce[0], std::log1p(std::exp(-60.0)), 1e-13);
  EXPECT_NEAR(bce[1], 60.0, 1e-12);  // both wrong by 60 for plane 1: (60 + 60) / 2
  const auto total = match_cost(f.inputs());
  EXPECT_NEAR(total[0], -2.0 + 5 * bce[0] + 5 * (1 - 3.0 / 3.0), 1e-12);
  EXPECT_NEAR(total[1], -2.0 + 5 * 60.0 + 5 * (1 - 1.0 / 3.0), 1e-12);
}

TEST(MatchCost, RefusesBadInputs) {
  const Fragment good = random_fragment(3, 10, 2, 1);
  auto expect_error = [](const Fragment& f, const std::string& needle, MatchCostOptions o = {}) {
    try {
      match_cost(f.inputs(), o);
      ADD_FAILURE() << "no error, expected: " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  Fragment f = good;
  f.gt[4] = 2;
  expect_error(f, "gt_plane[4] = 2 is outside -1 .. 1");
  f = good;
  f.mask_logits.pop_back();
  expect_error(f, "mask_logits has 29 values, 3 x 10 expected");
  f = good;
  f.class_logits[3] = std::numeric_limits<float>::quiet_NaN();
  expect_error(f, "class logit 1 of query 1 is not finite");
  f = good;
  f.mask_logits[2 * 10 + 7] = std::numeric_limits<float>::infinity();
  expect_error(f, "mask logit of query 2 at voxel 7 is not finite");
  MatchCostOptions o;
  o.num_samples = 0;
  expect_error(good, "num_samples must be >= 1", o);
  f = good;
  f.nv = 0;
  f.mask_logits.clear();
  f.gt.clear();
  expect_error(f, "no voxels");
}

TEST(MatchCost, VoxelSampleIsUniformDistinctSortedAndSeeded) {
  const auto a = sample_voxels(1000, 37, 11);
  ASSERT_EQ(a.size(), 37u);
  EXPECT_TRUE(std::is_sorted(a.begin(), a.end()));
  EXPECT_EQ(std::adjacent_find(a.begin(), a.end()), a.end()) << "repeated voxel";
  EXPECT_GE(a.front(), 0);
  EXPECT_LT(a.back(), 1000);
  EXPECT_EQ(sample_voxels(1000, 37, 11), a);
  EXPECT_NE(sample_voxels(1000, 37, 12), a);
  EXPECT_EQ(sample_voxels(5, 9, 1), (std::vector<int32_t>{0, 1, 2, 3, 4}));
  // Uniform: over 3000 seeds each of 40 voxels is drawn 3000 · 10/40 = 750 times on average (binomial sd
  // ≈ 23.7); every count within 6 sd.
  std::vector<int> hits(40, 0);
  for (uint64_t seed = 0; seed < 3000; ++seed) {
    for (int32_t v : sample_voxels(40, 10, seed)) ++hits[size_t(v)];
  }
  for (int v = 0; v < 40; ++v) EXPECT_NEAR(hits[size_t(v)], 750, 6 * 23.7) << "voxel " << v;
}

// ---- matcher ----

TEST(Matcher, QueriesThatPredictOnePlaneEachAreMatchedToIt) {
  // 9 queries, 6 GT planes; query q predicts plane perm[q] exactly (logit +6 inside, −6 outside) and is
  // confident; queries 6..8 predict noise and say "no plane".
  const std::vector<int> perm = {4, 0, 5, 2, 1, 3};
  nn::Rng rng(3, "matcher");
  Fragment f;
  f.nq = 9;
  f.nv = 301;
  f.ngt = 6;
  for (int v = 0; v < f.nv; ++v) f.gt.push_back(int32_t(rng.below(7)) - 1);
  for (int q = 0; q < f.nq; ++q) {
    f.class_logits.push_back(q < 6 ? 3.0f : -2.0f);
    f.class_logits.push_back(q < 6 ? -3.0f : 2.0f);
    for (int v = 0; v < f.nv; ++v) {
      f.mask_logits.push_back(q < 6 ? (f.gt[size_t(v)] == perm[size_t(q)] ? 6.0f : -6.0f)
                                    : float(rng.uniform(-1.0, 1.0)));
    }
  }
  for (int samples : {10000, 97}) {
    MatchOptions o;
    o.cost.num_samples = samples;
    o.cost.seed = 42;
    const auto m = match(f.inputs(), o);
    for (int q = 0; q < 9; ++q) EXPECT_EQ(m.gt_of_query[size_t(q)], q < 6 ? perm[size_t(q)] : -1) << q;
    for (int q = 0; q < 6; ++q) EXPECT_EQ(m.query_of_gt[size_t(perm[size_t(q)])], q);
    ASSERT_EQ(m.cost.size(), 54u);
    double total = 0;
    for (int q = 0; q < 6; ++q) total += m.cost[size_t(q) * 6 + perm[size_t(q)]];
    EXPECT_NEAR(m.total_cost, total, 1e-12);
  }
}

// Least cost with forced pairs and excluded queries, by brute force: the forced pairs fixed, excluded rows
// and the forced rows and columns forbidden for the solver's part.
double brute_force_constrained(const std::vector<double>& cost, int nq, int ngt,
                               const std::vector<std::pair<int, int>>& forced,
                               const std::vector<int>& excluded) {
  std::vector<double> c = cost;
  double fixed = 0;
  for (auto [q, g] : forced) {
    fixed += cost[size_t(q) * ngt + g];
    for (int k = 0; k < ngt; ++k) c[size_t(q) * ngt + k] = kInf;
    for (int r = 0; r < nq; ++r) c[size_t(r) * ngt + g] = kInf;
  }
  for (int q : excluded) {
    for (int k = 0; k < ngt; ++k) c[size_t(q) * ngt + k] = kInf;
  }
  // Drop the rows and columns that are all +inf, then brute-force the rest.
  std::vector<int> rows, cols;
  for (int r = 0; r < nq; ++r) {
    if (std::any_of(c.begin() + r * ngt, c.begin() + (r + 1) * ngt, [](double x) { return x != kInf; }))
      rows.push_back(r);
  }
  for (int k = 0; k < ngt; ++k) {
    bool any = false;
    for (int r : rows) any = any || c[size_t(r) * ngt + k] != kInf;
    if (any) cols.push_back(k);
  }
  std::vector<double> sub;
  for (int r : rows) {
    for (int k : cols) sub.push_back(c[size_t(r) * ngt + k]);
  }
  return fixed +
         (rows.empty() || cols.empty() ? 0.0 : brute_force_cost(sub, int(rows.size()), int(cols.size())));
}

TEST(Matcher, ForcedPairsAndExcludedQueriesAgainstBruteForce) {
  for (uint64_t seed = 0; seed < 60; ++seed) {
    nn::Rng rng(seed, "matcher-forced");
    const int nq = 3 + int(rng.below(5)), ngt = 1 + int(rng.below(5));
    std::vector<double> cost(size_t(nq) * ngt);
    for (double& x : cost) x = seed % 2 ? rng.uniform(0.0, 3.0) : double(rng.below(3));
    // Up to two forced pairs on distinct queries and planes, and one excluded query.
    std::vector<int> qs(static_cast<size_t>(nq)), gs(static_cast<size_t>(ngt));
    std::iota(qs.begin(), qs.end(), 0);
    std::iota(gs.begin(), gs.end(), 0);
    for (int i = nq - 1; i > 0; --i) std::swap(qs[size_t(i)], qs[rng.below(uint64_t(i + 1))]);
    for (int i = ngt - 1; i > 0; --i) std::swap(gs[size_t(i)], gs[rng.below(uint64_t(i + 1))]);
    const int nforced = std::min<int>(ngt, int(rng.below(3)));
    std::vector<std::pair<int, int>> forced;
    for (int i = 0; i < nforced; ++i) forced.push_back({qs[size_t(i)], gs[size_t(i)]});
    std::vector<int> excluded;
    if (rng.below(2)) excluded.push_back(qs[size_t(nforced)]);
    const std::string what = "seed " + std::to_string(seed);

    const auto m = match_with_cost(cost, nq, ngt, forced, excluded);
    for (auto [q, g] : forced) {
      EXPECT_EQ(m.gt_of_query[size_t(q)], g) << what;
      EXPECT_EQ(m.query_of_gt[size_t(g)], q) << what;
    }
    for (int q : excluded) EXPECT_EQ(m.gt_of_query[size_t(q)], -1) << what;
    int matched = 0;
    double total = 0;
    for (int q = 0; q < nq; ++q) {
      const int g = m.gt_of_query[size_t(q)];
      if (g < 0) continue;
      ++matched;
      EXPECT_EQ(m.query_of_gt[size_t(g)], q) << what;
      total += cost[size_t(q) * ngt + g];
    }
    const int free_queries = nq - nforced - int(excluded.size());
    EXPECT_EQ(matched, nforced + std::min(free_queries, ngt - nforced)) << what;
    EXPECT_NEAR(m.total_cost, total, 1e-12) << what;
    EXPECT_NEAR(m.total_cost, brute_force_constrained(cost, nq, ngt, forced, excluded), 1e-9) << what;
  }
}

TEST(Matcher, ForcingOverridesTheUnconstrainedOptimum) {
  // Unconstrained, query 0 takes plane 0 and query 1 plane 1; forcing (1, 0) moves query 0 to plane 1.
  const std::vector<double> cost = {0, 1,  //
                                    5, 0,  //
                                    9, 9};
  auto m = match_with_cost(cost, 3, 2, {}, {});
  EXPECT_EQ(m.gt_of_query, (std::vector<int>{0, 1, -1}));
  const std::vector<std::pair<int, int>> forced = {{1, 0}};
  m = match_with_cost(cost, 3, 2, forced, {});
  EXPECT_EQ(m.gt_of_query, (std::vector<int>{1, 0, -1}));
  EXPECT_DOUBLE_EQ(m.total_cost, 6.0);
  // Excluding query 0 as well leaves plane 1 to query 2.
  const std::vector<int> excluded = {0};
  m = match_with_cost(cost, 3, 2, forced, excluded);
  EXPECT_EQ(m.gt_of_query, (std::vector<int>{-1, 0, 1}));
  EXPECT_EQ(m.query_of_gt, (std::vector<int>{1, 2}));
  // More GT planes than free queries: the solver leaves one plane without a query.
  m = match_with_cost({0, 1, 2, 3, 4, 5}, 1, 6, {}, {});
  EXPECT_EQ(m.gt_of_query, (std::vector<int>{0}));
  EXPECT_EQ(std::count(m.query_of_gt.begin(), m.query_of_gt.end(), -1), 5);
}

TEST(Matcher, RefusesInconsistentForcedPairs) {
  const std::vector<double> cost(12, 1.0);
  auto expect_error = [&](std::vector<std::pair<int, int>> forced, std::vector<int> excluded,
                          const std::string& needle) {
    try {
      match_with_cost(cost, 4, 3, forced, excluded);
      ADD_FAILURE() << "no error, expected: " << needle;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  expect_error({{4, 0}}, {}, "forced pair (query 4, gt 0) is outside 4 queries x 3 GT planes");
  expect_error({{0, 1}, {0, 2}}, {}, "the query is already forced");
  expect_error({{0, 1}, {2, 1}}, {}, "the GT plane is already forced");
  expect_error({{0, 1}}, {0}, "query 0 is both forced and excluded");
  expect_error({}, {7}, "excluded query 7 is outside 0 .. 3");
  std::vector<double> inf_cost = cost;
  inf_cost[1] = kInf;
  EXPECT_THROW(match_with_cost(inf_cost, 4, 3, std::vector<std::pair<int, int>>{{0, 1}}, {}), Error);
}

}  // namespace
}  // namespace uniplane
