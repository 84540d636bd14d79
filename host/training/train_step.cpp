#include "host/training/train_step.h"

#include <chrono>
#include <cmath>
#include <optional>

#include "engine/vk/recorder.h"
#include "host/pipeline/pipeline.h"
#include "host/synth/synth_rng.h"
#include "host/training/fragment_targets.h"
#include "host/training/track_training.h"
#include "host/volume_net/coarse_to_fine.h"

namespace uniplane::host::training {

StepResult train_step(vk::Context& ctx, pipeline::PipelineModel& model, nn::Optimizer& optimizer,
                      const TrainConfig& c, const FragmentSample& sample, int64_t step, double lr,
                      const StepObserver* observer) {
  using Clock = std::chrono::steady_clock;
  const auto ms_since = [](Clock::time_point t) {
    return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
  };
  const auto t0 = Clock::now();
  StepResult r;
  pipeline::RunOptions ro;
  ro.mode = pipeline::PipelineMode::train;
  ro.caps = c.caps.empty() ? volume_net::training_caps() : c.caps;
  ro.seed = synth::derive_seed(c.seed, 3 * uint64_t(step));
  ro.keep_by_truth = c.keep_by_truth;
  ro.key_threshold = c.train_key_threshold;
  pipeline::StageTimings timings;
  ro.timings = &timings;
  LossOptions lo = c.loss;
  lo.match.seed = synth::derive_seed(c.seed, 3 * uint64_t(step) + 1);

  nn::Tape tape(ctx);
  tape.track(model.arena());
  vk::Recorder rec(ctx);
  model.zero_grad(rec);
  const auto stage_end = [observer](const char* stage) {
    if (observer && observer->on_stage_end) observer->on_stage_end(stage);
  };
  const auto recorded = [observer, &rec](const std::string& span) {
    if (observer && observer->on_recorded) observer->on_recorded(span, rec.dispatch_count());
  };
  if (observer) {
    // Each forward stage ends with a tape mark, which the backward passes at the start of that stage's
    // own backward.
    ro.on_stage_end = [&tape, stage_end, recorded](const char* stage) {
      stage_end(stage);
      const std::string span = std::string(stage) + " backward";
      tape.mark(span, [recorded, span](vk::Recorder&) { recorded(span); });
    };
  }
  auto t1 = Clock::now();
  // Recorded into rec: the losses and the backward of one fragment, or of the second of a pair whose
  // first ran without tape and handed its planes over as track queries.
  std::optional<FragmentLoss> loss;
  const pipeline::FragmentOutputs* y = nullptr;
  std::optional<pipeline::FragmentOutputs> single;
  std::optional<PairStepResult> pair;
  const FragmentTargets* t = nullptr;
  std::optional<FragmentTargets> single_targets;
  if (sample.fragments.size() >= 2 && !sample.mesh_gt) {
    const pipeline::FragmentInputs prev_in = upload_fragment(ctx, sample.fragments[0]);
    const pipeline::FragmentInputs next_in = upload_fragment(ctx, sample.fragments[1]);
    PairStepOptions po;
    po.prev_run = ro;
    po.prev_run.timings = nullptr;
    po.prev_run.on_stage_end = nullptr;  // the first fragment runs without the tape its marks need
    po.next_run = ro;
    po.next_run.seed = synth::derive_seed(c.seed, 3 * uint64_t(step) + 2);
    po.tracks.seed = synth::derive_seed(po.next_run.seed, 1);
    po.loss = lo;
    po.targets = c.targets;
    pair = train_pair_step(ctx, rec, tape, model, sample.scene, prev_in, next_in, po);
    y = &pair->next;
    t = &pair->next_targets;
    r.track_queries = pair->next.decoder.track_count;
    r.forward_ms = ms_since(t1);
  } else {
    const pipeline::FragmentInputs in = upload_fragment(ctx, sample.fragments.at(0));
    single = pipeline::run_fragment(ctx, model, in, ro, &tape);
    y = &*single;
    r.forward_ms = ms_since(t1);
    t1 = Clock::now();
    if (sample.mesh_gt) {
      MeshTargetOptions mo;
      mo.min_plane_voxels = c.targets.min_plane_voxels;
      mo.offset_scale_m = c.targets.offset_scale_m;
      single_targets = mesh_fragment_targets(*sample.mesh_gt, in, *y, mo);
    } else {
      single_targets = fragment_targets(sample.scene, in, *y, c.targets);
    }
    t = &*single_targets;
    r.targets_ms = ms_since(t1);
    stage_end("targets");
    recorded("losses");
    loss = fragment_loss(ctx, rec, &tape, loss_inputs(*y), *t, lo);
    recorded("loss backward");
    tape.backward(rec, loss->total);
    recorded("end");
  }
  r.backbone_ms = timings.backbone_ms;
  r.stages = timings;
  r.decoder_ms = timings.decoder_ms;
  r.voxels = y->coords.defined() ? y->coords.dim(0) : 0;
  r.keys = int64_t(y->key_rows.size());
  r.gt_planes = t->num_planes;
  t1 = Clock::now();
  rec.submit_and_wait();
  r.terms = pair ? pair->loss.read() : loss->read();
  r.backward_ms = ms_since(t1);
  stage_end("backward");
  t1 = Clock::now();
  if (std::isfinite(r.terms.total)) {
    vk::Recorder update(ctx);
    optimizer.step(update, lr);
    update.submit_and_wait();
    r.grad_norm = double(optimizer.read_grad_norm().at(0));
    r.updated = true;
  }
  r.update_ms = ms_since(t1);
  stage_end("update");
  r.ms = ms_since(t0);
  return r;
}

}  // namespace uniplane::host::training
