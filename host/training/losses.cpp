#include "host/training/losses.h"

#include <string>

#include "engine/nn/functional_losses.h"
#include "engine/nn/functional_rows.h"
#include "engine/util/error.h"
#include "host/pipeline/pipeline.h"

namespace uniplane::host::training {

namespace {

constexpr const char* kOp = "fragment_loss";

double value(const Tensor& t) {
  return t.defined() ? double(t.download<float>()[0]) : 0.0;
}

// total (+)= w · term; total may be undefined (the first term).
void accumulate(vk::Recorder& rec, nn::Tape* tape, Tensor& total, const Tensor& term, float w) {
  total = total.defined() ? nn::weighted_sum(rec, tape, total, 1.0f, term, w)
                          : nn::weighted_sum(rec, tape, term, w, term, 0.0f);
}

}  // namespace

LossInputs loss_inputs(const pipeline::FragmentOutputs& out) {
  LossInputs in;
  for (const auto& level : out.levels) in.occupancy_logits.push_back(level.output.logits);
  in.normal = out.normal;
  in.offset = out.offset;
  in.center = out.center;
  in.predictions = out.decoder.predictions;
  return in;
}

LossTerms FragmentLoss::read() const {
  LossTerms t;
  t.total = value(total);
  for (const Tensor& x : occupancy) t.occupancy.push_back(value(x));
  t.normal = value(normal);
  t.offset = value(offset);
  t.center = value(center);
  for (const Tensor& x : class_ce) t.class_ce.push_back(value(x));
  for (const Tensor& x : mask_bce) t.mask_bce.push_back(value(x));
  for (const Tensor& x : mask_dice) t.mask_dice.push_back(value(x));
  return t;
}

FragmentLoss fragment_loss(vk::Context& ctx, vk::Recorder& rec, nn::Tape* tape, const LossInputs& in,
                           const FragmentTargets& t, const LossOptions& o,
                           const std::vector<Match>* fixed_matches) {
  if (in.occupancy_logits.size() != t.occupancy.size())
    throw Error(std::string(kOp) + ": " + std::to_string(in.occupancy_logits.size()) +
                " levels of logits but targets for " + std::to_string(t.occupancy.size()));
  if (!(o.occupancy_pos_factor > 0) || !(o.no_object_weight > 0))
    throw Error(std::string(kOp) + ": occupancy_pos_factor and no_object_weight must be > 0");
  const int64_t n = int64_t(t.plane.size());
  for (const Tensor* x : {&in.normal, &in.offset, &in.center})
    if (!x->defined() || x->rank() != 2 || x->dim(0) != n || x->dim(1) != (x == &in.offset ? 1 : 3))
      throw Error(std::string(kOp) + ": the plane heads must be (N, 3), (N, 1), (N, 3) with N = " +
                  std::to_string(n) + " finest voxels of the targets");
  if (fixed_matches && fixed_matches->size() != in.predictions.size())
    throw Error(std::string(kOp) + ": " + std::to_string(fixed_matches->size()) + " fixed matches for " +
                std::to_string(in.predictions.size()) + " predictions");
  FragmentLoss loss;

  // Occupancy per level.
  for (size_t l = 0; l < t.occupancy.size(); ++l) {
    const Tensor& logits = in.occupancy_logits[l];
    const std::vector<float>& target = t.occupancy[l];
    if (!logits.defined() || logits.numel() != int64_t(target.size()))
      throw Error(std::string(kOp) + ": level " + std::to_string(l) + " has " +
                  std::to_string(logits.defined() ? logits.numel() : 0) + " logits for " +
                  std::to_string(target.size()) + " targets");
    if (target.empty()) {
      loss.occupancy.emplace_back();
      continue;
    }
    double pos = 0;
    for (float x : target) pos += x;
    const double neg = double(target.size()) - pos;
    ops::BceOptions bo;
    bo.pos_weight = pos > 0 && neg > 0 ? float(o.occupancy_pos_factor * neg / pos) : 1.0f;
    const Tensor tt = Tensor::from(ctx, logits.shape(), target, "occupancy_target");
    loss.occupancy.push_back(nn::bce_with_logits_loss(rec, tape, logits, tt, bo));
    accumulate(rec, tape, loss.total, loss.occupancy.back(), o.occupancy_weight);
  }

  // Plane parameters on the GT-plane voxels.
  std::vector<int32_t> rows;
  std::vector<float> normal, offset, center;
  const std::vector<float> predicted_normal = n > 0 ? in.normal.download<float>() : std::vector<float>{};
  for (int64_t v = 0; v < n; ++v) {
    if (t.plane[size_t(v)] < 0) continue;
    rows.push_back(int32_t(v));
    double along = 0;  // â·n: the offset target follows the predicted normal's sign
    for (size_t a = 0; a < 3; ++a)
      along += double(predicted_normal[3 * size_t(v) + a]) * t.normal[3 * size_t(v) + a];
    offset.push_back(along < 0 ? -t.offset[size_t(v)] : t.offset[size_t(v)]);
    for (size_t a = 0; a < 3; ++a) {
      normal.push_back(t.normal[3 * size_t(v) + a]);
      center.push_back(t.center[3 * size_t(v) + a]);
    }
  }
  if (!rows.empty()) {
    const int64_t m = int64_t(rows.size());
    const Tensor r = Tensor::from(ctx, {m}, rows, "plane_voxel_rows");
    const auto term = [&](const Tensor& pred, const std::vector<float>& target, int64_t cols,
                          const char* name) {
      const Tensor picked = nn::gather_rows(rec, tape, pred, r);
      return nn::mse_loss(rec, tape, picked, Tensor::from(ctx, {m, cols}, target, name));
    };
    const Tensor picked_normal = nn::gather_rows(rec, tape, in.normal, r);
    loss.normal =
        nn::cosine_distance_loss(rec, tape, picked_normal, Tensor::from(ctx, {m, 3}, normal, "normal_target"),
                                 ops::CosineOptions{true, 1e-6f});
    loss.offset = term(in.offset, offset, 1, "offset_target");
    loss.center = term(in.center, center, 3, "center_target");
    accumulate(rec, tape, loss.total, loss.normal, o.normal_weight);
    accumulate(rec, tape, loss.total, loss.offset, o.offset_weight);
    accumulate(rec, tape, loss.total, loss.center, o.center_weight);
  }

  // Mask2Former's set loss per prediction.
  const Tensor class_weights =
      Tensor::from(ctx, {2}, std::vector<float>{1.0f, o.no_object_weight}, "class_weights");
  for (size_t p = 0; p < in.predictions.size(); ++p) {
    const decoder::DecoderPrediction& pred = in.predictions[p];
    const int64_t nq = pred.class_logits.defined() ? pred.class_logits.dim(0) : 0;
    if (nq == 0) throw Error(std::string(kOp) + ": prediction " + std::to_string(p) + " has no queries");
    if (pred.class_logits.shape() != Shape{nq, 2} || pred.mask_logits.shape() != Shape{nq, n})
      throw Error(std::string(kOp) + ": prediction " + std::to_string(p) +
                  " must have class logits (Nq, 2) and mask logits (Nq, N) with N = " + std::to_string(n));
    if (fixed_matches) {
      const Match& f = (*fixed_matches)[p];
      if (f.query_of_gt.size() != size_t(t.num_planes) || f.gt_of_query.size() != size_t(nq))
        throw Error(std::string(kOp) + ": fixed match " + std::to_string(p) + " does not fit " +
                    std::to_string(nq) + " queries and " + std::to_string(t.num_planes) + " GT planes");
      std::vector<char> used(size_t(nq), 0);
      for (int q : f.query_of_gt) {
        if (q < -1 || q >= nq || (q >= 0 && used[size_t(q)]))
          throw Error(std::string(kOp) + ": fixed match " + std::to_string(p) +
                      " names a query out of range or twice");
        if (q >= 0) used[size_t(q)] = 1;
      }
      loss.matches.push_back(f);
    } else if (t.num_planes == 0) {
      loss.matches.push_back(Match{{}, std::vector<int>(size_t(nq), -1), {}, 0});
    } else {
      const std::vector<float> cls = pred.class_logits.download<float>();
      const std::vector<float> masks = pred.mask_logits.download<float>();
      MatchInputs mi;
      mi.num_queries = int(nq);
      mi.num_voxels = int(n);
      mi.num_gt = t.num_planes;
      mi.class_logits = cls;
      mi.mask_logits = masks;
      mi.gt_plane = t.plane;
      MatchOptions mo;
      mo.cost = o.match;
      mo.cost.seed = o.match.seed + p;
      loss.matches.push_back(match(mi, mo));
    }
    const Match& mt = loss.matches.back();

    std::vector<int32_t> cls_target(size_t(nq), 1);
    std::vector<int32_t> queries;
    std::vector<float> mask_target;
    for (int g = 0; g < t.num_planes; ++g) {
      const int q = mt.query_of_gt[size_t(g)];
      if (q < 0) continue;
      cls_target[size_t(q)] = 0;
      queries.push_back(q);
      for (int64_t v = 0; v < n; ++v) mask_target.push_back(t.plane[size_t(v)] == g ? 1.0f : 0.0f);
    }
    loss.class_ce.push_back(nn::softmax_cross_entropy_loss(
        rec, tape, pred.class_logits, Tensor::from(ctx, {nq}, cls_target, "class_target"), class_weights));
    accumulate(rec, tape, loss.total, loss.class_ce.back(), o.class_weight);
    if (queries.empty() || n == 0) {
      loss.mask_bce.emplace_back();
      loss.mask_dice.emplace_back();
      continue;
    }
    const int64_t mq = int64_t(queries.size());
    const Tensor picked =
        nn::gather_rows(rec, tape, pred.mask_logits, Tensor::from(ctx, {mq}, queries, "matched_queries"));
    const Tensor target = Tensor::from(ctx, {mq, n}, mask_target, "mask_target");
    loss.mask_bce.push_back(nn::bce_with_logits_loss(rec, tape, picked, target));
    loss.mask_dice.push_back(nn::dice_loss(rec, tape, picked, target));
    accumulate(rec, tape, loss.total, loss.mask_bce.back(), o.mask_weight);
    accumulate(rec, tape, loss.total, loss.mask_dice.back(), o.dice_weight);
  }
  if (!loss.total.defined()) throw Error(std::string(kOp) + ": no loss term (no voxels and no predictions)");
  return loss;
}

}  // namespace uniplane::host::training
