// Tracking training on consecutive fragment pairs, TrackFormer style (research/ops-anchors.md §3): the
// previous fragment runs without gradient, its decoder output embeddings of the queries matched to its GT
// planes become the next fragment's track queries (the first Nt decoder queries, host/decoder), and the
// next fragment's matching forces each track query onto the GT plane it follows.
//
//   prev ─ run_fragment (no tape) ─ last prediction's Hungarian match ─ select_tracks ─> track queries
//   next + track queries ─ run_fragment (tape) ─ track_matches (forced / excluded) ─ fragment_loss ─>
//   backward
//
// GT plane identity across fragments is the generator's scene plane id (FragmentTargets::scene_plane); the
// compact GT ids differ per fragment. The track queries are host copies of prev's embeddings, so no
// gradient reaches the previous fragment (TrackFormer's track_backprop_prev_frame: False).
//
// Augmentation (seeded, per step):
//   false negatives  each matched GT plane's track is dropped with drop_probability (independent per
//                    track; TrackFormer's code instead keeps a uniform-size random subset, its config's
//                    0.4 acting as an on-switch);
//   false positives  per kept track, with false_positive_probability, one more track query copied from an
//                    UNMATCHED query of prev (distinct, uniform among them; TrackFormer weights them by the
//                    distance to a matched box); its target is "no plane".
// Its class CE keeps LossOptions::no_object_weight (TrackFormer's eos-weight switch would leave padding
// unweighted; fragment_loss has one weight per class).
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/nn/tape.h"
#include "engine/vk/recorder.h"
#include "host/decoder/plane_decoder.h"
#include "host/pipeline/pipeline.h"
#include "host/synth/synth_scene.h"
#include "host/training/fragment_targets.h"
#include "host/training/losses.h"
#include "host/training/matcher.h"

namespace uniplane::host::training {

struct TrackTrainingOptions {
  double drop_probability = 0.1;            // per matched track, in [0, 1]
  double false_positive_probability = 0.1;  // per kept track, in [0, 1]
  uint64_t seed = 0;                        // fresh per training step
};

// Which rows of prev's output embeddings become track queries, in this order: the kept tracks by
// increasing compact GT id of prev, then the padding.
struct TrackSelection {
  std::vector<int> prev_query;   // Nt rows of prev.decoder.queries
  std::vector<int> scene_plane;  // Nt: the scene plane each follows, −1 for padding
  int matched = 0;               // prev GT planes with a query (the candidates)
  int dropped = 0;               // of them, dropped
  int padding = 0;               // false-positive rows (the last `padding` of the Nt)
};

// The selection on the host. Draws from nn::Rng(seed, "track_queries"), in this order: one uniform u per
// matched GT plane in increasing compact id (dropped when u < drop_probability), one uniform per kept track
// in the same order (one padding row when u < false_positive_probability), then the padding rows by a
// partial Fisher–Yates over the unmatched queries in increasing index (rng.below(remaining) picks among
// those left); at most as many padding rows as unmatched queries. Throws uniplane::Error for a
// probability outside [0, 1], prev_scene_plane not of the match's GT count, or a matched query outside
// the match's queries.
TrackSelection select_tracks(const Match& prev_last_match, std::span<const int> prev_scene_plane,
                             const TrackTrainingOptions& options);

struct TrackQuerySet {
  Tensor queries;  // (Nt, hidden) f32 for FragmentInputs::track_queries; undefined when Nt = 0
  TrackSelection selection;
  int64_t size() const { return int64_t(selection.prev_query.size()); }
};

// The Hungarian match of prev's last decoder prediction to its targets (the matching the track queries
// come from), with the cost seed cost.seed + the prediction's index, as fragment_loss seeds it. A fragment
// without predictions or GT planes matches nothing.
Match last_prediction_match(const pipeline::FragmentOutputs& prev, const FragmentTargets& prev_targets,
                            const MatchCostOptions& cost);

// select_tracks on prev_last_match, then the chosen rows of prev.decoder.queries (downloaded: prev's
// producer must have finished, as after run_fragment) uploaded as the track-query tensor. Throws
// uniplane::Error when the match does not fit prev's queries or prev_targets' planes.
TrackQuerySet make_track_queries(const pipeline::FragmentOutputs& prev, const FragmentTargets& prev_targets,
                                 const Match& prev_last_match, const TrackTrainingOptions& options,
                                 vk::Context& ctx);

// Per track query: the next fragment's compact GT id of the scene plane it follows, or −1 (its plane is
// absent there, or padding).
std::vector<int> track_targets(std::span<const int> track_scene_plane, const FragmentTargets& next_targets);

// The next fragment's matching, one per decoder prediction (deep supervision): track query t is forced to
// track_targets()[t] when that is >= 0, else excluded ("no plane"); the remaining GT planes are matched
// among the learned queries by matcher.h's match with the cost options and seed cost.seed + prediction
// index (as fragment_loss). Pass the result to fragment_loss as fixed_matches. Downloads the logits (their
// producer must have finished). Throws uniplane::Error when next.track_count is not the number of tracks.
std::vector<Match> track_matches(const decoder::DecoderOutputs& next, const FragmentTargets& next_targets,
                                 std::span<const int> track_scene_plane, const MatchCostOptions& cost);

struct PairStepOptions {
  // The previous fragment's run, never with a tape: train mode (batch statistics, as the next one) or
  // eval. The next fragment's run must be train mode (it records onto the tape).
  pipeline::RunOptions prev_run{.mode = pipeline::PipelineMode::train};
  pipeline::RunOptions next_run{.mode = pipeline::PipelineMode::train};
  TrackTrainingOptions tracks;
  LossOptions loss;  // loss.match also matches prev (last_prediction_match)
  FragmentTargetOptions targets;
};

struct PairStepResult {
  pipeline::FragmentOutputs prev, next;
  FragmentTargets prev_targets, next_targets;
  Match prev_match;            // prev's last prediction
  TrackQuerySet tracks;        // the next fragment's track queries
  std::vector<int> track_gt;   // track_targets(tracks, next_targets)
  std::vector<Match> matches;  // next, per prediction (track_matches)
  FragmentLoss loss;           // next's losses under `matches`
};

// One tracking training step on a pair of fragments of `scene`: runs prev without tape, builds the track
// queries, runs next (its own track_queries replaced) with `tape`, matches with track_matches and records
// fragment_loss and tape.backward into rec. The caller zeroes the gradients (in rec, before), then runs the
// optimizer in rec, submits and waits; the tape must track model.arena() and live until then.
PairStepResult train_pair_step(vk::Context& ctx, vk::Recorder& rec, nn::Tape& tape,
                               pipeline::PipelineModel& model, const synth::SynthScene& scene,
                               const pipeline::FragmentInputs& prev_in,
                               const pipeline::FragmentInputs& next_in, const PairStepOptions& options);

}  // namespace uniplane::host::training
