#include "host/training/track_training.h"

#include <algorithm>
#include <string>
#include <utility>

#include "engine/nn/rng.h"
#include "engine/util/error.h"

namespace uniplane::host::training {

namespace {

void check_probability(double p, const char* name) {
  if (!(p >= 0 && p <= 1))
    throw Error(std::string("track training: ") + name + " must be in [0, 1] (got " + std::to_string(p) +
                ")");
}

// One prediction's host arrays as MatchInputs (the vectors must outlive the result).
MatchInputs match_inputs(const decoder::DecoderPrediction& pred, const FragmentTargets& targets,
                         std::vector<float>& cls, std::vector<float>& masks) {
  cls = pred.class_logits.download<float>();
  masks = pred.mask_logits.download<float>();
  MatchInputs mi;
  mi.num_queries = int(pred.class_logits.dim(0));
  mi.num_voxels = int(targets.plane.size());
  mi.num_gt = targets.num_planes;
  mi.class_logits = cls;
  mi.mask_logits = masks;
  mi.gt_plane = targets.plane;
  return mi;
}

Match empty_match(int num_queries, int num_gt) {
  return Match{std::vector<int>(size_t(num_gt), -1), std::vector<int>(size_t(num_queries), -1), {}, 0};
}

}  // namespace

TrackSelection select_tracks(const Match& m, std::span<const int> prev_scene_plane,
                             const TrackTrainingOptions& o) {
  check_probability(o.drop_probability, "drop_probability");
  check_probability(o.false_positive_probability, "false_positive_probability");
  if (prev_scene_plane.size() != m.query_of_gt.size())
    throw Error("select_tracks: " + std::to_string(prev_scene_plane.size()) +
                " scene plane ids for a match of " + std::to_string(m.query_of_gt.size()) + " GT planes");
  for (int q : m.query_of_gt)
    if (q < -1 || q >= int(m.gt_of_query.size()))
      throw Error("select_tracks: the match names query " + std::to_string(q) + " of " +
                  std::to_string(m.gt_of_query.size()));
  nn::Rng rng(o.seed, "track_queries");
  TrackSelection s;
  for (size_t g = 0; g < m.query_of_gt.size(); ++g) {
    if (m.query_of_gt[g] < 0) continue;
    ++s.matched;
    if (rng.uniform() < o.drop_probability) {
      ++s.dropped;
      continue;
    }
    s.prev_query.push_back(m.query_of_gt[g]);
    s.scene_plane.push_back(prev_scene_plane[g]);
  }
  int wanted = 0;
  for (size_t t = 0; t < s.prev_query.size(); ++t) wanted += rng.uniform() < o.false_positive_probability;

  std::vector<int> unmatched;
  for (size_t q = 0; q < m.gt_of_query.size(); ++q)
    if (m.gt_of_query[q] < 0) unmatched.push_back(int(q));
  const int pad = std::min(wanted, int(unmatched.size()));
  for (int k = 0; k < pad; ++k) {  // partial Fisher–Yates: distinct, uniform
    const size_t j = size_t(k) + size_t(rng.below(uint64_t(unmatched.size() - size_t(k))));
    std::swap(unmatched[size_t(k)], unmatched[j]);
    s.prev_query.push_back(unmatched[size_t(k)]);
    s.scene_plane.push_back(-1);
  }
  s.padding = pad;
  return s;
}

Match last_prediction_match(const pipeline::FragmentOutputs& prev, const FragmentTargets& t,
                            const MatchCostOptions& cost) {
  const auto& preds = prev.decoder.predictions;
  if (preds.empty()) return empty_match(0, t.num_planes);
  const int nq = int(preds.back().class_logits.dim(0));
  if (t.num_planes == 0) return empty_match(nq, 0);
  std::vector<float> cls, masks;
  const MatchInputs mi = match_inputs(preds.back(), t, cls, masks);
  MatchOptions mo;
  mo.cost = cost;
  mo.cost.seed = cost.seed + (preds.size() - 1);
  return match(mi, mo);
}

TrackQuerySet make_track_queries(const pipeline::FragmentOutputs& prev, const FragmentTargets& prev_targets,
                                 const Match& prev_last_match, const TrackTrainingOptions& options,
                                 vk::Context& ctx) {
  const Tensor& q = prev.decoder.queries;
  const int64_t nq = q.defined() ? q.dim(0) : 0;
  if (prev_last_match.gt_of_query.size() != size_t(nq) ||
      prev_last_match.query_of_gt.size() != size_t(prev_targets.num_planes))
    throw Error("make_track_queries: the match has " + std::to_string(prev_last_match.gt_of_query.size()) +
                " queries x " + std::to_string(prev_last_match.query_of_gt.size()) + " GT planes, prev has " +
                std::to_string(nq) + " queries and " + std::to_string(prev_targets.num_planes) +
                " GT planes");
  TrackQuerySet out;
  out.selection = select_tracks(prev_last_match, prev_targets.scene_plane, options);
  const int64_t nt = out.size();
  if (nt == 0) return out;
  const int64_t hidden = q.dim(1);
  const std::vector<float> all = q.download<float>();
  std::vector<float> rows;
  rows.reserve(size_t(nt * hidden));
  for (int r : out.selection.prev_query)
    rows.insert(rows.end(), all.begin() + r * hidden, all.begin() + (r + 1) * hidden);
  out.queries = Tensor::from(ctx, {nt, hidden}, rows, "track_queries");
  return out;
}

std::vector<int> track_targets(std::span<const int> track_scene_plane, const FragmentTargets& next) {
  std::vector<int> gt(track_scene_plane.size(), -1);
  for (size_t t = 0; t < gt.size(); ++t) {
    if (track_scene_plane[t] < 0) continue;
    for (size_t g = 0; g < next.scene_plane.size(); ++g)
      if (next.scene_plane[g] == track_scene_plane[t]) gt[t] = int(g);
  }
  return gt;
}

std::vector<Match> track_matches(const decoder::DecoderOutputs& next, const FragmentTargets& next_targets,
                                 std::span<const int> track_scene_plane, const MatchCostOptions& cost) {
  if (next.track_count != int64_t(track_scene_plane.size()))
    throw Error("track_matches: the decoder ran with " + std::to_string(next.track_count) +
                " track queries, " + std::to_string(track_scene_plane.size()) + " tracks given");
  MatchOptions mo;
  mo.cost = cost;
  const std::vector<int> gt = track_targets(track_scene_plane, next_targets);
  for (size_t t = 0; t < gt.size(); ++t) {
    if (gt[t] >= 0)
      mo.forced.emplace_back(int(t), gt[t]);
    else
      mo.excluded_queries.push_back(int(t));
  }
  std::vector<Match> out;
  for (size_t p = 0; p < next.predictions.size(); ++p) {
    const int nq = int(next.predictions[p].class_logits.dim(0));
    if (next_targets.num_planes == 0) {
      out.push_back(empty_match(nq, 0));
      continue;
    }
    std::vector<float> cls, masks;
    const MatchInputs mi = match_inputs(next.predictions[p], next_targets, cls, masks);
    mo.cost.seed = cost.seed + p;
    out.push_back(match(mi, mo));
  }
  return out;
}

PairStepResult train_pair_step(vk::Context& ctx, vk::Recorder& rec, nn::Tape& tape,
                               pipeline::PipelineModel& model, const synth::SynthScene& scene,
                               const pipeline::FragmentInputs& prev_in,
                               const pipeline::FragmentInputs& next_in, const PairStepOptions& o) {
  if (o.next_run.mode != pipeline::PipelineMode::train)
    throw Error("train_pair_step: the next fragment must run in train mode (it records onto the tape)");
  PairStepResult r;
  // 1. prev without gradient, matched to its GT: the source of the track queries.
  r.prev = pipeline::run_fragment(ctx, model, prev_in, o.prev_run);
  r.prev_targets = fragment_targets(scene, prev_in, r.prev, o.targets);
  r.prev_match = last_prediction_match(r.prev, r.prev_targets, o.loss.match);
  r.tracks = make_track_queries(r.prev, r.prev_targets, r.prev_match, o.tracks, ctx);

  // 2. next with the track queries, on the tape.
  pipeline::FragmentInputs in = next_in;
  in.track_queries = r.tracks.queries;
  r.next = pipeline::run_fragment(ctx, model, in, o.next_run, &tape);
  r.next_targets = fragment_targets(scene, in, r.next, o.targets);

  // 3. Forced matching, losses, backward.
  r.track_gt = track_targets(r.tracks.selection.scene_plane, r.next_targets);
  if (!r.next.decoder.predictions.empty())
    r.matches = track_matches(r.next.decoder, r.next_targets, r.tracks.selection.scene_plane, o.loss.match);
  r.loss = fragment_loss(ctx, rec, &tape, loss_inputs(r.next), r.next_targets, o.loss, &r.matches);
  tape.backward(rec, r.loss.total);
  return r;
}

}  // namespace uniplane::host::training
