// The fragment losses (host/training/losses.h) on a small random case: two levels of 37 and 53 occupancy
// logits, 29 finest voxels with GT planes 0..2 (and −1), two decoder predictions of 5 queries.
//  - every term against a double evaluation of its formula (occupancy BCE with PlanarRecon's pos weight;
//    1 − |cos| of the normal, MSE of the offset, its target signed by the predicted normal, and of the
//    centre on the GT-plane voxels; class CE with the no-object weight; mask BCE and dice on the matched
//    pairs, the matching as fragment_loss made it), and the weighted total; tolerance 1e-5 relative
//    (float shaders, fixed-order sums);
//  - the matching is the Hungarian optimum: no other assignment of GT planes to distinct queries has a
//    lower cost (brute force over all 5·4·3 assignments);
//  - central differences of the total (matching held fixed through fixed_matches, h = 1e-2 on logits of
//    order 1) against the tape's gradient for entries of every input: tolerance 1e-2 |g| + 2e-3;
//  - bad shapes and fixed matches are refused.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "engine/util/error.h"
#include "host/training/losses.h"
#include "tests/reference/losses.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace tr = host::training;

class TrainingLosses : public test::VkTest {};

constexpr int kN = 29, kQ = 5, kGt = 3, kPreds = 2;
constexpr int kLevels[2] = {37, 53};

struct Case {
  std::vector<std::vector<float>> occ;  // per level logits
  std::vector<float> normal, offset, center;
  std::vector<std::vector<float>> cls, mask;  // per prediction
  tr::FragmentTargets t;
};

Case random_case() {
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-1.5f, 1.5f);
  const auto fill = [&](size_t n) {
    std::vector<float> v(n);
    for (float& x : v) x = u(rng);
    return v;
  };
  Case c;
  for (int n : kLevels) {
    c.occ.push_back(fill(size_t(n)));
    std::vector<float> t(static_cast<size_t>(n));
    for (float& x : t) x = u(rng) > 0.6f ? 1.0f : 0.0f;
    c.t.occupancy.push_back(t);
  }
  c.normal = fill(3 * kN);
  c.offset = fill(kN);
  c.center = fill(3 * kN);
  for (int p = 0; p < kPreds; ++p) {
    c.cls.push_back(fill(2 * kQ));
    c.mask.push_back(fill(size_t(kQ * kN)));
  }
  c.t.num_planes = kGt;
  for (int v = 0; v < kN; ++v) c.t.plane.push_back(v % 7 == 6 ? -1 : (v * 5 + 1) % kGt);
  c.t.normal = fill(3 * kN);
  c.t.offset = fill(kN);
  c.t.center = fill(3 * kN);
  return c;
}

struct Device {
  tr::LossInputs in;
  std::vector<Tensor> leaves;
};

Device upload(vk::Context& ctx, const Case& c) {
  Device d;
  for (size_t l = 0; l < c.occ.size(); ++l)
    d.in.occupancy_logits.push_back(Tensor::from(ctx, {int64_t(c.occ[l].size())}, c.occ[l], "occ"));
  d.in.normal = Tensor::from(ctx, {kN, 3}, c.normal, "normal");
  d.in.offset = Tensor::from(ctx, {kN, 1}, c.offset, "offset");
  d.in.center = Tensor::from(ctx, {kN, 3}, c.center, "center");
  for (int p = 0; p < kPreds; ++p)
    d.in.predictions.push_back({Tensor::from(ctx, {kQ, 2}, c.cls[size_t(p)], "class"),
                                Tensor::from(ctx, {kQ, kN}, c.mask[size_t(p)], "mask")});
  d.leaves = d.in.occupancy_logits;
  for (const Tensor& x : {d.in.normal, d.in.offset, d.in.center}) d.leaves.push_back(x);
  for (const auto& p : d.in.predictions) {
    d.leaves.push_back(p.class_logits);
    d.leaves.push_back(p.mask_logits);
  }
  return d;
}

double softplus(double x) {
  return x > 0 ? x + std::log1p(std::exp(-x)) : std::log1p(std::exp(x));
}
double sigmoid(double x) {
  return 1.0 / (1.0 + std::exp(-x));
}

// The double reference of every term, for the given matching.
tr::LossTerms reference(const Case& c, const std::vector<tr::Match>& matches, const tr::LossOptions& o) {
  tr::LossTerms r;
  for (size_t l = 0; l < c.occ.size(); ++l) {
    const auto& x = c.occ[l];
    const auto& t = c.t.occupancy[l];
    double pos = 0;
    for (float v : t) pos += v;
    const double pw = o.occupancy_pos_factor * (double(t.size()) - pos) / pos, sum = [&] {
      double s = 0;
      for (size_t i = 0; i < x.size(); ++i) s += pw * t[i] * softplus(-x[i]) + (1 - t[i]) * softplus(x[i]);
      return s;
    }();
    r.occupancy.push_back(sum / double(x.size()));
    r.total += o.occupancy_weight * r.occupancy.back();
  }
  double sn = 0, so = 0, sc = 0, m = 0;
  for (int v = 0; v < kN; ++v) {
    if (c.t.plane[size_t(v)] < 0) continue;
    ++m;
    double at = 0, aa = 0, tt = 0;
    for (int a = 0; a < 3; ++a) {
      const size_t i = size_t(3 * v + a);
      at += double(c.normal[i]) * c.t.normal[i];
      aa += double(c.normal[i]) * c.normal[i];
      tt += double(c.t.normal[i]) * c.t.normal[i];
    }
    sn += 1 - std::abs(at) / (std::sqrt(aa) * std::sqrt(tt));
    const double sigma = at < 0 ? -1 : 1;  // the offset target follows the predicted normal's sign
    so += std::pow(double(c.offset[size_t(v)]) - sigma * c.t.offset[size_t(v)], 2);
    for (int a = 0; a < 3; ++a) {
      const size_t i = size_t(3 * v + a);
      sc += std::pow(double(c.center[i]) - c.t.center[i], 2);
    }
  }
  r.normal = sn / m;
  r.offset = so / m;
  r.center = sc / (3 * m);
  r.total += o.normal_weight * r.normal + o.offset_weight * r.offset + o.center_weight * r.center;
  for (int p = 0; p < kPreds; ++p) {
    const auto& cls = c.cls[size_t(p)];
    const auto& mask = c.mask[size_t(p)];
    const tr::Match& mt = matches[size_t(p)];
    double num = 0, den = 0;
    for (int q = 0; q < kQ; ++q) {
      const int y = mt.gt_of_query[size_t(q)] >= 0 ? 0 : 1;
      const double w = y == 0 ? 1.0 : o.no_object_weight;
      const double a = cls[size_t(2 * q)], b = cls[size_t(2 * q + 1)];
      const double lse =
          std::max(a, b) + std::log(std::exp(a - std::max(a, b)) + std::exp(b - std::max(a, b)));
      num += w * (lse - (y == 0 ? a : b));
      den += w;
    }
    r.class_ce.push_back(num / den);
    double bce = 0, dice = 0, pairs = 0;
    for (int g = 0; g < kGt; ++g) {
      const int q = mt.query_of_gt[size_t(g)];
      if (q < 0) continue;
      ++pairs;
      double pt = 0, ps = 0, ts = 0;
      for (int v = 0; v < kN; ++v) {
        const double x = mask[size_t(q * kN + v)], t = c.t.plane[size_t(v)] == g ? 1 : 0;
        bce += t * softplus(-x) + (1 - t) * softplus(x);
        pt += sigmoid(x) * t;
        ps += sigmoid(x);
        ts += t;
      }
      dice += 1 - (2 * pt + 1) / (ps + ts + 1);
    }
    r.mask_bce.push_back(bce / (pairs * kN));
    r.mask_dice.push_back(dice / pairs);
    r.total += o.class_weight * r.class_ce.back() + o.mask_weight * r.mask_bce.back() +
               o.dice_weight * r.mask_dice.back();
  }
  return r;
}

double total_of(vk::Context& ctx, const Case& c, const tr::LossOptions& o,
                const std::vector<tr::Match>& fixed) {
  const Device d = upload(ctx, c);
  vk::Recorder rec(ctx);
  const tr::FragmentLoss loss = tr::fragment_loss(ctx, rec, nullptr, d.in, c.t, o, &fixed);
  rec.submit_and_wait();
  return loss.read().total;
}

TEST_F(TrainingLosses, TermsMatchTheDoubleReferenceAndFiniteDifferences) {
  Case c = random_case();
  tr::LossOptions o;
  o.match.num_samples = 1000;  // every voxel
  const Device d = upload(ctx(), c);
  nn::Tape tape(ctx());
  for (const Tensor& leaf : d.leaves) tape.track(leaf);
  tr::FragmentLoss loss;
  {
    vk::Recorder rec(ctx());
    loss = tr::fragment_loss(ctx(), rec, &tape, d.in, c.t, o);
    tape.backward(rec, loss.total);
    rec.submit_and_wait();
  }
  ASSERT_EQ(loss.matches.size(), size_t(kPreds));
  const tr::LossTerms got = loss.read();
  const tr::LossTerms want = reference(c, loss.matches, o);
  const auto near = [](double a, double b) { EXPECT_NEAR(a, b, 1e-5 * std::max(1.0, std::abs(b))); };
  ASSERT_EQ(got.occupancy.size(), want.occupancy.size());
  for (size_t l = 0; l < want.occupancy.size(); ++l) near(got.occupancy[l], want.occupancy[l]);
  near(got.normal, want.normal);
  near(got.offset, want.offset);
  near(got.center, want.center);
  for (int p = 0; p < kPreds; ++p) {
    SCOPED_TRACE(p);
    near(got.class_ce[size_t(p)], want.class_ce[size_t(p)]);
    near(got.mask_bce[size_t(p)], want.mask_bce[size_t(p)]);
    near(got.mask_dice[size_t(p)], want.mask_dice[size_t(p)]);
    // The matching is optimal on its own cost matrix (brute force over injective GT → query maps).
    const tr::Match& mt = loss.matches[size_t(p)];
    double best = 1e300;
    for (int a = 0; a < kQ; ++a)
      for (int b = 0; b < kQ; ++b)
        for (int e = 0; e < kQ; ++e)
          if (a != b && a != e && b != e)
            best = std::min(
                best, mt.cost[size_t(a * kGt)] + mt.cost[size_t(b * kGt + 1)] + mt.cost[size_t(e * kGt + 2)]);
    EXPECT_NEAR(mt.total_cost, best, 1e-9);
    for (int g = 0; g < kGt; ++g) EXPECT_GE(mt.query_of_gt[size_t(g)], 0) << "5 queries cover 3 GT planes";
  }
  near(got.total, want.total);

  // Central differences of the total with the matching fixed.
  const double h = 1e-2;
  struct Probe {
    size_t leaf;
    size_t index;
  };
  // Leaves: occupancy 0, 1; normal 2; offset 3; centre 4; class 5, 7 and mask 6, 8 of predictions 0, 1.
  // Mask entries in the rows of matched queries (the only rows with a mask gradient) and of one other.
  std::vector<Probe> probes = {{0, 3}, {1, 50}, {2, 4}, {3, 6}, {4, 2}, {5, 1}, {5, 8}, {7, 9}};
  ASSERT_EQ(d.leaves.size(), 9u);
  for (int p = 0; p < kPreds; ++p) {
    const auto& q = loss.matches[size_t(p)].query_of_gt;
    for (int g = 0; g < kGt; ++g)
      probes.push_back({size_t(6 + 2 * p), size_t(q[size_t(g)] * kN + 5 * g + 3)});
    for (int r = 0; r < kQ; ++r)
      if (loss.matches[size_t(p)].gt_of_query[size_t(r)] < 0) {
        probes.push_back({size_t(6 + 2 * p), size_t(r * kN + 11)});
        break;
      }
  }
  for (const Probe& pr : probes) {
    SCOPED_TRACE("leaf " + std::to_string(pr.leaf) + " [" + std::to_string(pr.index) + "]");
    const Tensor* g = tape.find_grad(d.leaves[pr.leaf]);
    ASSERT_NE(g, nullptr);
    const double analytic = g->download<float>()[pr.index];
    Case e = c;
    std::vector<std::vector<float>*> vals;
    for (auto& v : e.occ) vals.push_back(&v);
    vals.push_back(&e.normal);
    vals.push_back(&e.offset);
    vals.push_back(&e.center);
    for (int p = 0; p < kPreds; ++p) {
      vals.push_back(&e.cls[size_t(p)]);
      vals.push_back(&e.mask[size_t(p)]);
    }
    const double fd = ref::central_difference_in_place(
        *vals[pr.leaf], h, [&] { return total_of(ctx(), e, o, loss.matches); }, {pr.index})[0];
    EXPECT_NEAR(analytic, fd, 1e-2 * std::abs(analytic) + 2e-3);
  }
}

TEST_F(TrainingLosses, RefusesBadShapesAndMatches) {
  const Case c = random_case();
  const Device d = upload(ctx(), c);
  vk::Recorder rec(ctx());
  tr::FragmentTargets t = c.t;
  t.plane.pop_back();  // 28 targets for 29 voxels
  t.normal.resize(3 * 28);
  EXPECT_THROW(tr::fragment_loss(ctx(), rec, nullptr, d.in, t, {}), Error);
  t = c.t;
  t.occupancy.pop_back();
  EXPECT_THROW(tr::fragment_loss(ctx(), rec, nullptr, d.in, t, {}), Error);
  std::vector<tr::Match> fixed(kPreds);
  EXPECT_THROW(tr::fragment_loss(ctx(), rec, nullptr, d.in, c.t, {}, &fixed), Error);  // wrong sizes
  for (auto& m : fixed) {
    m.query_of_gt = {1, 1, 2};  // query 1 twice
    m.gt_of_query = {-1, 0, 2, -1, -1};
  }
  EXPECT_THROW(tr::fragment_loss(ctx(), rec, nullptr, d.in, c.t, {}, &fixed), Error);
}

}  // namespace
}  // namespace uniplane
