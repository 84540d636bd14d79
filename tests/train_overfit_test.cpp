// A tiny overfit: the `tiny` pipeline preset trained on one rendered fragment (seed 5: 3 views at 64x48,
// 24³ at 16 cm, three GT planes) with every loss of host/training/losses.h and AdamW. The voxel sets are
// held fixed (keep by the occupancy ground truth, fixed caps and seed) and every finest voxel is a decoder
// key, so only the parameters change between steps. After kSteps steps the total loss (mean of the last
// three steps) must be below kFraction (1/4) of the first step's, and the number of GT planes whose
// matched query's mask (sigmoid > 0.5 over the finest voxels, last decoder prediction) has IoU > 0.5 with
// the GT plane must rise from the first step and reach at least two (the run is deterministic: it ends
// below 1/10 of its start with all three planes; the bounds leave room for other devices' rounding).
// Prints the curve every 10 steps.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "engine/nn/optimizer.h"
#include "engine/vk/recorder.h"
#include "host/pipeline/pipeline.h"
#include "host/pipeline/synth_fragment.h"
#include "host/synth/scene_generator.h"
#include "host/training/fragment_targets.h"
#include "host/training/losses.h"
#include "tests/support/test_device.h"
#include "tests/support/tiny_training.h"

namespace uniplane {
namespace {

namespace tr = host::training;

class TrainOverfit : public test::VkTest {};

constexpr int kSteps = 40;
constexpr double kFraction = 0.25;

// GT planes whose matched query's mask has IoU > 0.5.
int good_planes(const tr::FragmentTargets& t, const tr::Match& m, const std::vector<float>& mask_logits) {
  const size_t n = t.plane.size();
  int good = 0;
  for (int g = 0; g < t.num_planes; ++g) {
    const int q = m.query_of_gt[size_t(g)];
    if (q < 0) continue;
    double inter = 0, uni = 0;
    for (size_t v = 0; v < n; ++v) {
      const bool p = mask_logits[size_t(q) * n + v] > 0, gt = t.plane[v] == g;
      inter += p && gt;
      uni += p || gt;
    }
    good += uni > 0 && inter / uni > 0.5 ? 1 : 0;
  }
  return good;
}

TEST_F(TrainOverfit, OneFragmentLossFalls) {
  pipeline::SynthFragmentOptions so = pipeline::SynthFragmentOptions::tiny();
  so.scene_seed = 5;
  const pipeline::FragmentInputs in = pipeline::synth_fragment(ctx(), so).inputs;
  const host::synth::SynthScene scene = host::synth::generate_scene(so.scene_seed);

  pipeline::PipelineConfig config = pipeline::PipelineConfig::preset("tiny");
  config.decoder.key_threshold = 1e-6;  // every finest voxel is a key, whatever the occupancy logits
  pipeline::PipelineModel model(config);
  model.materialize(ctx(), 7);
  const pipeline::RunOptions ro = test::teacher_forced_tiny_run();
  nn::AdamWOptions ao;
  ao.weight_decay = 0;
  ao.clip.max_norm = 5.0;  // PlanarRecon's clipping
  nn::AdamW adamw(model.arena(), ao);
  tr::LossOptions lo;

  std::vector<double> total;
  std::vector<int> good;
  int num_planes = 0;
  for (int step = 0; step < kSteps; ++step) {
    nn::Tape tape(ctx());
    tape.track(model.arena());
    const pipeline::FragmentOutputs y = pipeline::run_fragment(ctx(), model, in, ro, &tape);
    const tr::FragmentTargets t = tr::fragment_targets(scene, in, y);
    ASSERT_FALSE(y.decoder.predictions.empty());
    num_planes = t.num_planes;
    lo.match.seed = uint64_t(1000 * step);
    vk::Recorder rec(ctx());
    model.zero_grad(rec);
    const tr::FragmentLoss loss = tr::fragment_loss(ctx(), rec, &tape, tr::loss_inputs(y), t, lo);
    tape.backward(rec, loss.total);
    adamw.step(rec, 1e-3);
    rec.submit_and_wait();
    const tr::LossTerms terms = loss.read();
    ASSERT_TRUE(std::isfinite(terms.total)) << "step " << step;
    total.push_back(terms.total);
    good.push_back(
        good_planes(t, loss.matches.back(), y.decoder.predictions.back().mask_logits.download<float>()));
    if (step % 10 == 0 || step == kSteps - 1) {
      double occ = 0;
      for (double x : terms.occupancy) occ += x;
      std::printf(
          "step %2d total %.4f occ %.4f normal %.4f offset %.4f centre %.4f class %.4f bce %.4f "
          "dice %.4f planes IoU>0.5 %d of %d\n",
          step, terms.total, occ, terms.normal, terms.offset, terms.center, terms.class_ce.back(),
          terms.mask_bce.back(), terms.mask_dice.back(), good.back(), t.num_planes);
    }
  }
  ASSERT_GE(num_planes, 2);
  const double last = (total[kSteps - 1] + total[kSteps - 2] + total[kSteps - 3]) / 3;
  EXPECT_LT(last, kFraction * total.front()) << "first " << total.front() << ", last three " << last;
  EXPECT_GT(good.back(), good.front());
  EXPECT_GE(good.back(), 2);
}

}  // namespace
}  // namespace uniplane
