// Tracking training on fragment pairs (host/training/track_training.h):
//   - select_tracks follows its documented draw order exactly (an independent replay of the seed's
//     stream), and over many seeds its drop and padding rates match the probabilities (binomial
//     tolerance: 5 standard deviations) with padding spread evenly over the unmatched queries;
//   - track_matches forces each track query onto the next fragment's GT id of its scene plane, excludes
//     vanished tracks and padding (even where the plain matcher would give them a plane), and leaves the
//     other GT planes to an optimal assignment among the learned queries (brute force), per prediction
//     with its own cost seed;
//   - consecutive_fragments puts the views further along one camera path; start_frame 0 keeps the old
//     poses;
//   - train_pair_step on two consecutive rendered tiny fragments of scene 1 (tracks that persist, one
//     that vanishes, padding, new planes): the track rows are prev's embeddings, the forced matching is
//     the loss's in every prediction, the loss is finite and the gradient reaches every decoder parameter;
//   - a short overfit (8 AdamW steps on that pair) brings the track queries' share of the set loss below
//     0.6 of its start (the deterministic run ends near 0.47; in so few steps mostly the class and mask
//     BCE terms fall, the forced tracks' dice barely moves; the prev matching is unsupervised here and
//     changes from step to step, as it would early in training).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <numeric>

#include "engine/nn/optimizer.h"
#include "engine/nn/rng.h"
#include "engine/vk/recorder.h"
#include "host/pipeline/pipeline.h"
#include "host/pipeline/synth_fragment.h"
#include "host/synth/camera_path.h"
#include "host/synth/scene_generator.h"
#include "host/training/track_training.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace tr = host::training;

// A match of `nq` queries to GT planes given by query_of_gt.
tr::Match make_match(int nq, const std::vector<int>& query_of_gt) {
  tr::Match m;
  m.query_of_gt = query_of_gt;
  m.gt_of_query.assign(size_t(nq), -1);
  for (size_t g = 0; g < query_of_gt.size(); ++g)
    if (query_of_gt[g] >= 0) m.gt_of_query[size_t(query_of_gt[g])] = int(g);
  return m;
}

TEST(SelectTracks, FollowsTheSeed) {
  const tr::Match m = make_match(12, {3, -1, 7, 0, 10});
  const std::vector<int> scene{4, 8, 15, 16, 23};
  for (uint64_t seed : {1u, 17u, 99u}) {
    tr::TrackTrainingOptions o;
    o.drop_probability = 0.3;
    o.false_positive_probability = 0.6;
    o.seed = seed;
    const tr::TrackSelection s = tr::select_tracks(m, scene, o);

    // The documented stream, replayed.
    nn::Rng rng(seed, "track_queries");
    std::vector<int> rows, planes;
    int dropped = 0;
    for (int g : {0, 2, 3, 4}) {
      if (rng.uniform() < 0.3) {
        ++dropped;
        continue;
      }
      rows.push_back(m.query_of_gt[size_t(g)]);
      planes.push_back(scene[size_t(g)]);
    }
    int wanted = 0;
    for (size_t t = 0; t < rows.size(); ++t) wanted += rng.uniform() < 0.6;
    std::vector<int> unmatched{1, 2, 4, 5, 6, 8, 9, 11};
    for (int k = 0; k < wanted; ++k) {
      std::swap(unmatched[size_t(k)], unmatched[size_t(k) + rng.below(unmatched.size() - size_t(k))]);
      rows.push_back(unmatched[size_t(k)]);
      planes.push_back(-1);
    }
    EXPECT_EQ(s.prev_query, rows) << "seed " << seed;
    EXPECT_EQ(s.scene_plane, planes) << "seed " << seed;
    EXPECT_EQ(s.matched, 4);
    EXPECT_EQ(s.dropped, dropped);
    EXPECT_EQ(s.padding, wanted);
    EXPECT_EQ(tr::select_tracks(m, scene, o).prev_query, s.prev_query) << "not deterministic";
  }

  tr::TrackTrainingOptions keep_all;
  keep_all.drop_probability = 0;
  keep_all.false_positive_probability = 0;
  const tr::TrackSelection all = tr::select_tracks(m, scene, keep_all);
  EXPECT_EQ(all.prev_query, (std::vector<int>{3, 7, 0, 10}));
  EXPECT_EQ(all.scene_plane, (std::vector<int>{4, 15, 16, 23}));
  keep_all.false_positive_probability = 1;  // one padding row per track, capped by the unmatched count
  EXPECT_EQ(tr::select_tracks(m, scene, keep_all).padding, 4);
  EXPECT_EQ(tr::select_tracks(make_match(5, {3, 1, 0, 4}), std::vector<int>{1, 2, 3, 4}, keep_all).padding,
            1);
  keep_all.drop_probability = 1;
  EXPECT_TRUE(tr::select_tracks(m, scene, keep_all).prev_query.empty());

  tr::TrackTrainingOptions bad;
  bad.drop_probability = 1.5;
  EXPECT_THROW(tr::select_tracks(m, scene, bad), Error);
  bad.drop_probability = 0.1;
  bad.false_positive_probability = -0.1;
  EXPECT_THROW(tr::select_tracks(m, scene, bad), Error);
  EXPECT_THROW(tr::select_tracks(m, std::vector<int>{1, 2}, tr::TrackTrainingOptions{}), Error);
  tr::Match out_of_range = m;
  out_of_range.query_of_gt[1] = 12;
  EXPECT_THROW(tr::select_tracks(out_of_range, scene, tr::TrackTrainingOptions{}), Error);
}

TEST(SelectTracks, RatesMatchProbabilities) {
  // 20 queries, 8 matched: 12 unmatched, more than the padding rows ever wanted (<= 8), so no cap.
  const tr::Match m = make_match(20, {0, 2, 5, 6, 9, 13, 14, 19});
  const std::vector<int> scene{10, 11, 12, 13, 14, 15, 16, 17};
  constexpr int kDraws = 3000;
  for (const auto& [p_drop, p_fp] : {std::pair{0.1, 0.1}, std::pair{0.4, 0.25}}) {
    double drops = 0, tracks = 0, pads = 0;
    std::vector<double> picked(20, 0);
    for (int d = 0; d < kDraws; ++d) {
      tr::TrackTrainingOptions o;
      o.drop_probability = p_drop;
      o.false_positive_probability = p_fp;
      o.seed = uint64_t(d);
      const tr::TrackSelection s = tr::select_tracks(m, scene, o);
      drops += s.dropped;
      tracks += double(s.prev_query.size() - size_t(s.padding));
      pads += s.padding;
      std::vector<int> pad_rows(s.prev_query.end() - s.padding, s.prev_query.end());
      std::sort(pad_rows.begin(), pad_rows.end());
      ASSERT_EQ(std::adjacent_find(pad_rows.begin(), pad_rows.end()), pad_rows.end()) << "repeated padding";
      for (int q : pad_rows) {
        ASSERT_EQ(m.gt_of_query[size_t(q)], -1) << "padding from a matched query";
        picked[size_t(q)] += 1;
      }
    }
    const double trials = 8.0 * kDraws;
    EXPECT_NEAR(drops / trials, p_drop, 5 * std::sqrt(p_drop * (1 - p_drop) / trials));
    EXPECT_NEAR(pads / tracks, p_fp, 5 * std::sqrt(p_fp * (1 - p_fp) / tracks));
    for (int q = 0; q < 20; ++q) {
      if (m.gt_of_query[size_t(q)] >= 0) continue;
      const double share = picked[size_t(q)] / pads, want = 1.0 / 12;
      EXPECT_NEAR(share, want, 5 * std::sqrt(want * (1 - want) / pads)) << "unmatched query " << q;
    }
  }
}

class TrackMatches : public test::VkTest {};

TEST_F(TrackMatches, ForcedExcludedAndOptimalRest) {
  constexpr int kTracks = 4, kLearned = 5, kQueries = kTracks + kLearned, kVoxels = 30;
  nn::Rng rng(2024);
  tr::FragmentTargets next;
  next.num_planes = 4;
  next.scene_plane = {2, 5, 7, 9};
  for (int v = 0; v < kVoxels; ++v) next.plane.push_back(v < 20 ? v % 4 : int(rng.below(5)) - 1);
  // Tracks: scene plane 5 (GT 1), 11 (vanished), padding, 9 (GT 3).
  const std::vector<int> track_scene{5, 11, -1, 9};
  EXPECT_EQ(tr::track_targets(track_scene, next), (std::vector<int>{1, -1, -1, 3}));

  decoder::DecoderOutputs out;
  out.track_count = kTracks;
  std::vector<std::vector<float>> class_host, mask_host;
  for (int p = 0; p < 3; ++p) {
    std::vector<float> cls(2 * kQueries), masks(size_t(kQueries) * kVoxels);
    for (float& x : cls) x = float(rng.uniform(-2, 2));
    for (float& x : masks) x = float(rng.uniform(-3, 3));
    // The vanished track and the padding look exactly like GT planes 0 and 2.
    for (const auto& [q, g] : {std::pair{1, 0}, std::pair{2, 2}}) {
      cls[size_t(2 * q)] = 6;
      cls[size_t(2 * q + 1)] = -6;
      for (int v = 0; v < kVoxels; ++v)
        masks[size_t(q * kVoxels + v)] = next.plane[size_t(v)] == g ? 9.0f : -9.0f;
    }
    out.predictions.push_back({Tensor::from(ctx(), {kQueries, 2}, cls, "cls"),
                               Tensor::from(ctx(), {kQueries, kVoxels}, masks, "masks")});
    class_host.push_back(cls);
    mask_host.push_back(masks);
  }
  tr::MatchCostOptions cost;
  cost.num_samples = 17;  // < Nv: each prediction's own seed draws its own sample
  cost.seed = 40;

  const std::vector<tr::Match> ms = tr::track_matches(out, next, track_scene, cost);
  ASSERT_EQ(ms.size(), 3u);
  for (int p = 0; p < 3; ++p) {
    tr::MatchInputs mi;
    mi.num_queries = kQueries;
    mi.num_voxels = kVoxels;
    mi.num_gt = 4;
    mi.class_logits = class_host[size_t(p)];
    mi.mask_logits = mask_host[size_t(p)];
    mi.gt_plane = next.plane;
    tr::MatchCostOptions cp = cost;
    cp.seed = cost.seed + uint64_t(p);
    const std::vector<double> want_cost = tr::match_cost(mi, cp);
    tr::MatchOptions plain;
    plain.cost = cp;
    const tr::Match free_match = tr::match(mi, plain);
    ASSERT_EQ(free_match.query_of_gt[0], 1) << "the plain matcher must prefer the vanished track";
    ASSERT_EQ(free_match.query_of_gt[2], 2) << "the plain matcher must prefer the padding";

    const tr::Match& m = ms[size_t(p)];
    EXPECT_EQ(m.cost, want_cost) << "prediction " << p << ": not its own seed's cost";
    EXPECT_EQ(m.gt_of_query[0], 1);
    EXPECT_EQ(m.gt_of_query[1], -1) << "vanished track matched";
    EXPECT_EQ(m.gt_of_query[2], -1) << "padding matched";
    EXPECT_EQ(m.gt_of_query[3], 3);
    // GT 0 and 2 go to distinct learned queries at the least cost (brute force).
    const int q0 = m.query_of_gt[0], q2 = m.query_of_gt[2];
    ASSERT_GE(q0, kTracks);
    ASSERT_GE(q2, kTracks);
    double best = INFINITY;
    for (int a = kTracks; a < kQueries; ++a)
      for (int b = kTracks; b < kQueries; ++b)
        if (a != b) best = std::min(best, want_cost[size_t(a * 4 + 0)] + want_cost[size_t(b * 4 + 2)]);
    EXPECT_NEAR(want_cost[size_t(q0 * 4)] + want_cost[size_t(q2 * 4 + 2)], best, 1e-9);
    EXPECT_NEAR(m.total_cost, best + want_cost[size_t(0 * 4 + 1)] + want_cost[size_t(3 * 4 + 3)], 1e-9);
  }
  EXPECT_THROW(tr::track_matches(out, next, std::vector<int>{5, 11, -1}, cost), Error);
}

class ConsecutiveFragments : public test::VkTest {};

TEST_F(ConsecutiveFragments, ViewsFurtherAlongOnePath) {
  pipeline::SynthFragmentOptions so = pipeline::SynthFragmentOptions::tiny();
  so.scene_seed = 5;
  so.occupancy_strides = {};
  const host::synth::SynthScene scene = host::synth::generate_scene(so.scene_seed);
  const auto pair = pipeline::consecutive_fragments(so, 2);
  ASSERT_EQ(pair.size(), 2u);
  EXPECT_EQ(pair[0].start_frame, 0);
  EXPECT_EQ(pair[1].start_frame, 30);
  EXPECT_EQ(pair[1].path_frames, 60);
  const auto path = host::synth::camera_path(scene, 60, so.scene_seed);
  for (int k = 0; k < 2; ++k) {
    const pipeline::SynthFragment f = pipeline::synth_fragment(ctx(), pair[size_t(k)]);
    for (int v = 0; v < 3; ++v)
      EXPECT_TRUE(f.inputs.views[size_t(v)].pose.isApprox(path[size_t(30 * k + 10 * v)], 1e-12))
          << "fragment " << k << " view " << v;
  }
  // Defaults: today's views (a path just long enough).
  const auto short_path = host::synth::camera_path(scene, 30, so.scene_seed);
  const pipeline::SynthFragment f0 = pipeline::synth_fragment(ctx(), so);
  for (int v = 0; v < 3; ++v)
    EXPECT_TRUE(f0.inputs.views[size_t(v)].pose.isApprox(short_path[size_t(10 * v)], 1e-12));

  pipeline::SynthFragmentOptions bad = so;
  bad.start_frame = -1;
  EXPECT_THROW(pipeline::synth_fragment(ctx(), bad), Error);
  bad.start_frame = 10;
  bad.path_frames = 30;  // the last view is frame 30
  EXPECT_THROW(pipeline::synth_fragment(ctx(), bad), Error);
  EXPECT_THROW(pipeline::consecutive_fragments(so, 0), Error);
}

// The pair of the pair-step tests: scene 5's first two tiny fragments, the tiny model with every finest
// voxel a decoder key, voxel sets fixed by the occupancy truth.
class PairStep : public test::VkTest {
 protected:
  void SetUp() override {
    test::VkTest::SetUp();
    pipeline::SynthFragmentOptions so = pipeline::SynthFragmentOptions::tiny();
    so.scene_seed = 1;
    const auto pair = pipeline::consecutive_fragments(so, 2);
    prev_ = pipeline::synth_fragment(ctx(), pair[0]).inputs;
    next_ = pipeline::synth_fragment(ctx(), pair[1]).inputs;
    scene_ = host::synth::generate_scene(so.scene_seed);
    config_ = pipeline::PipelineConfig::preset("tiny");
    config_.decoder.key_threshold = 1e-6;
    for (pipeline::RunOptions* r : {&options_.prev_run, &options_.next_run}) {
      r->caps = {40, 96, 160};
      r->keep_by_truth = true;
    }
    options_.prev_run.seed = 3;
    options_.next_run.seed = 4;
    // Every matched track kept, one padding row each: the selection is the same for every seed.
    options_.tracks.drop_probability = 0;
    options_.tracks.false_positive_probability = 1;
  }

  pipeline::FragmentInputs prev_, next_;
  host::synth::SynthScene scene_;
  pipeline::PipelineConfig config_;
  tr::PairStepOptions options_;
};

TEST_F(PairStep, ForcedMatchingFiniteLossDecoderGradient) {
  pipeline::PipelineModel model(config_);
  model.materialize(ctx(), 7);
  nn::Tape tape(ctx());
  tape.track(model.arena());
  vk::Recorder rec(ctx());
  model.zero_grad(rec);
  const auto t0 = std::chrono::steady_clock::now();
  const tr::PairStepResult r = tr::train_pair_step(ctx(), rec, tape, model, scene_, prev_, next_, options_);
  rec.submit_and_wait();
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  std::printf("pair step (tiny, 2 decoder layers, %lld track queries): %.0f ms\n",
              static_cast<long long>(r.tracks.size()), ms);

  const tr::TrackSelection& s = r.tracks.selection;
  ASSERT_GE(s.matched, 2);
  EXPECT_EQ(s.dropped, 0);
  EXPECT_EQ(s.padding, std::min(s.matched, int(r.prev_match.gt_of_query.size()) - s.matched));
  ASSERT_EQ(r.tracks.size(), s.matched + s.padding);
  EXPECT_EQ(r.next.decoder.track_count, r.tracks.size());
  EXPECT_EQ(r.next.decoder.queries.dim(0), r.tracks.size() + config_.decoder.queries);
  int present = 0;
  for (int64_t t = 0; t < r.tracks.size(); ++t) {
    const int plane = s.scene_plane[size_t(t)];
    EXPECT_EQ(plane < 0, t >= s.matched);
    if (plane >= 0) {
      const int prev_gt = r.prev_match.gt_of_query[size_t(s.prev_query[size_t(t)])];
      EXPECT_EQ(r.prev_targets.scene_plane[size_t(prev_gt)], plane);
    }
    const int g = r.track_gt[size_t(t)];
    present += g >= 0;
    if (g >= 0) {
      EXPECT_EQ(r.next_targets.scene_plane[size_t(g)], plane);
    }
  }
  std::printf("prev: %d GT planes, %d matched; next: %d GT planes, %d of the tracks' planes present\n",
              r.prev_targets.num_planes, s.matched, r.next_targets.num_planes, present);
  ASSERT_GE(present, 2) << "too few planes of the first fragment in the second";
  ASSERT_LT(present, s.matched) << "the pair should have a vanished track (its exclusion is checked)";
  ASSERT_GE(s.padding, 1);
  ASSERT_EQ(r.matches.size(), size_t(config_.decoder.layers + 1));
  ASSERT_EQ(r.loss.matches.size(), r.matches.size());
  for (size_t p = 0; p < r.matches.size(); ++p) {
    EXPECT_EQ(r.loss.matches[p].gt_of_query, r.matches[p].gt_of_query);
    for (int64_t t = 0; t < r.tracks.size(); ++t)
      EXPECT_EQ(r.matches[p].gt_of_query[size_t(t)], r.track_gt[size_t(t)]) << "prediction " << p;
  }
  // The track rows are prev's output embeddings of the selected queries.
  const std::vector<float> prev_q = r.prev.decoder.queries.download<float>(),
                           tracks = r.tracks.queries.download<float>();
  const int64_t h = config_.decoder.hidden;
  for (int64_t t = 0; t < r.tracks.size(); ++t)
    for (int64_t c = 0; c < h; ++c)
      ASSERT_EQ(tracks[size_t(t * h + c)], prev_q[size_t(s.prev_query[size_t(t)] * h + c)]);

  const tr::LossTerms terms = r.loss.read();
  ASSERT_TRUE(std::isfinite(terms.total));
  EXPECT_GT(terms.total, 0);
  int decoder_params = 0;
  for (const nn::Parameter* p : model.arena().parameters()) {
    if (p->name.rfind("plane_decoder.", 0) != 0) continue;
    ++decoder_params;
    double sq = 0;
    for (float g : p->grad.download<float>()) {
      ASSERT_TRUE(std::isfinite(g)) << p->name;
      sq += double(g) * g;
    }
    EXPECT_GT(sq, 0) << p->name << " has no gradient";
  }
  EXPECT_GT(decoder_params, 10);
}

// The track queries' share of the set loss on the last prediction (host, LossOptions' default weights):
// per track, 2 · w · CE of its class (w = 1 towards "plane" when forced, 0.1 towards "no plane" when
// excluded) plus, when forced, 5 · mask BCE (mean over voxels) + 5 · dice; the mean over the tracks.
double track_query_loss(const tr::PairStepResult& r) {
  const decoder::DecoderPrediction& last = r.next.decoder.predictions.back();
  const std::vector<float> cls = last.class_logits.download<float>(),
                           masks = last.mask_logits.download<float>();
  const size_t n = r.next_targets.plane.size();
  double total = 0;
  for (size_t t = 0; t < r.track_gt.size(); ++t) {
    const double a = cls[2 * t], b = cls[2 * t + 1],
                 lse = std::max(a, b) + std::log1p(std::exp(-std::abs(a - b)));
    const int g = r.track_gt[t];
    total += 2 * (g >= 0 ? 1.0 : 0.1) * (lse - (g >= 0 ? a : b));
    if (g < 0) continue;
    double bce = 0, inter = 0, sp = 0, st = 0;
    for (size_t v = 0; v < n; ++v) {
      const double x = masks[t * n + v], y = r.next_targets.plane[v] == g ? 1 : 0;
      bce += std::max(x, 0.0) - x * y + std::log1p(std::exp(-std::abs(x)));
      const double s = 1 / (1 + std::exp(-x));
      inter += s * y;
      sp += s;
      st += y;
    }
    total += 5 * bce / double(n) + 5 * (1 - (2 * inter + 1) / (sp + st + 1));
  }
  return total / double(r.track_gt.size());
}

TEST_F(PairStep, OverfitLowersTrackQueryLoss) {
  constexpr int kSteps = 8;
  pipeline::PipelineModel model(config_);
  model.materialize(ctx(), 7);
  nn::AdamWOptions ao;
  ao.weight_decay = 0;
  ao.clip.max_norm = 5.0;
  nn::AdamW adamw(model.arena(), ao);
  std::vector<double> track_loss;
  for (int step = 0; step < kSteps; ++step) {
    const auto t0 = std::chrono::steady_clock::now();
    nn::Tape tape(ctx());
    tape.track(model.arena());
    vk::Recorder rec(ctx());
    model.zero_grad(rec);
    options_.loss.match.seed = uint64_t(1000 * step);
    const tr::PairStepResult r = tr::train_pair_step(ctx(), rec, tape, model, scene_, prev_, next_, options_);
    adamw.step(rec, 3e-3);
    rec.submit_and_wait();
    const double ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_TRUE(std::isfinite(r.loss.read().total));
    track_loss.push_back(track_query_loss(r));
    std::printf("step %d total %.4f track queries %.4f (%lld tracks) %.0f ms\n", step, r.loss.read().total,
                track_loss.back(), static_cast<long long>(r.tracks.size()), ms);
  }
  const double last = (track_loss[kSteps - 1] + track_loss[kSteps - 2]) / 2;
  EXPECT_LT(last, 0.6 * track_loss.front()) << "first " << track_loss.front() << ", last two " << last;
}

}  // namespace
}  // namespace uniplane
