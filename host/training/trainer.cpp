#include "host/training/trainer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "engine/nn/checkpoint.h"
#include "engine/util/error.h"
#include "host/shaders/host_shaders.h"
#include "host/synth/scene_writer.h"
#include "host/synth/synth_rng.h"
#include "host/synth/textures.h"
#include "host/training/sample_loader.h"
#include "host/training/train_step.h"
#include "host/training/validation.h"
#include "host/util/atomic_file.h"
#include "host/util/loss_curve.h"

namespace uniplane::host::training {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

std::string duration(double s) {
  char b[32];
  if (s < 60)
    std::snprintf(b, sizeof b, "%.0f s", s);
  else if (s < 3600)
    std::snprintf(b, sizeof b, "%d min %02d s", int(s) / 60, int(s) % 60);
  else
    std::snprintf(b, sizeof b, "%d h %02d min", int(s) / 3600, int(s) / 60 % 60);
  return b;
}

std::string checkpoint_name(int64_t step) {
  char b[64];
  std::snprintf(b, sizeof b, "step_%08lld.safetensors", static_cast<long long>(step));
  return b;
}

// grad_norm: the global gradient norm before clipping (clip_norm caps the update, so a norm far above it
// means every step is scaled down).
const std::vector<std::string> kLossNames = {"total", "occupancy", "normal", "offset",   "center",
                                             "class", "mask",      "dice",   "grad_norm"};
const std::vector<std::string> kValNames = {"F", "precision", "recall", "VOI", "RI", "SC", "acc_m", "comp_m"};

std::vector<double> loss_row(const LossTerms& t, double grad_norm) {
  double occ = 0;
  for (double v : t.occupancy) occ += v;
  const auto last = [](const std::vector<double>& v) { return v.empty() ? 0.0 : v.back(); };
  return {t.total,           occ,      t.normal, t.offset, t.center, last(t.class_ce), last(t.mask_bce),
          last(t.mask_dice), grad_norm};
}

// The rows of a curve up to and including `step` (what a resumed run keeps of its predecessor's log).
LossCurve curve_until(const std::string& path, const std::vector<std::string>& names, int64_t step) {
  LossCurve c;
  c.loss_names = names;
  if (!fs::exists(path)) return c;
  const LossCurve old = read_loss_curve_csv(path);
  if (old.loss_names != names) throw Error(path + ": its columns are not this trainer's");
  for (size_t i = 0; i < old.step.size(); ++i)
    if (old.step[i] <= step) c.add(old.step[i], old.losses[i], old.lr[i], old.step_ms[i]);
  return c;
}

// Sample i: a training scene and the draws of its sample, from (seed, i) alone.
SampleRequest sample_request(const TrainConfig& c, const DataSpec& d, int64_t i) {
  const uint64_t h = synth::derive_seed(c.seed ^ 0x747261696eull, uint64_t(i));
  SampleRequest r;
  r.scene_seed = d.train_seed + synth::mix64(h) % uint64_t(d.train_scenes);
  r.sample_seed = synth::derive_seed(h, 1);
  synth::Rng rng(synth::derive_seed(h, 2));
  r.count = rng.chance(c.pair_fraction) ? 2 : 1;
  if (!d.real.empty() && rng.chance(d.real_fraction)) {
    r.real_scene = int(synth::mix64(r.sample_seed) % d.real.size());
    r.count = 1;
  }
  return r;
}

std::vector<std::string> prepare_val_scenes(vk::Context& ctx, const DataSpec& d, const std::string& dir,
                                            std::ostream& log) {
  std::vector<std::string> dirs;
  const std::vector<uint64_t> seeds = d.val_scene_seeds();
  for (size_t i = 0; i < seeds.size(); ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "synth_s%llu_%03d", static_cast<unsigned long long>(d.val_seed), int(i));
    const std::string path = (fs::path(dir) / name).string();
    dirs.push_back(path);
    if (fs::exists(fs::path(path) / "planes_mesh.ply")) continue;
    synth::SynthWriteOptions w;
    w.frames = d.val_frames;
    w.width = d.val_width;
    w.height = d.val_height;
    w.overwrite = true;
    if (d.photos) w.scene.photos = synth::find_photos(synth::default_photo_dirs());
    const auto r = synth::write_synth_scene(ctx, path, seeds[i], w);
    log << "validation scene " << i + 1 << "/" << seeds.size() << ": " << r.dir << " (" << r.frames
        << " frames, " << r.planes_listed << " planes)" << std::endl;
  }
  return dirs;
}

nlohmann::json run_json(const TrainConfig& c, const DataSpec& d, const TrainRunOptions& o) {
  nlohmann::json j = {{"train", c.to_json()}, {"data", d.to_json()}, {"command", o.command}};
  if (!o.init.empty()) j["init"] = o.init;
  return j;
}

}  // namespace

SynthSampleOptions synth_sample_options(const TrainConfig& c, const DataSpec& d) {
  SynthSampleOptions o;
  o.fragments = c.model.fragments;
  o.width = int(c.model.backbone.width);
  o.height = int(c.model.backbone.height);
  o.scene_frames = d.scene_frames;
  if (d.photos) o.scene.photos = synth::find_photos(synth::default_photo_dirs());
  o.occupancy_strides.assign(c.model.coarse_to_fine.strides.begin(), c.model.coarse_to_fine.strides.end());
  o.augment = c.augment;
  return o;
}

std::string newest_checkpoint(const std::string& run_dir) {
  const fs::path dir = fs::path(run_dir) / "checkpoints";
  if (!fs::is_directory(dir)) return "";
  std::string best;
  for (const auto& e : fs::directory_iterator(dir)) {
    const std::string n = e.path().filename().string();
    if (n.rfind("step_", 0) == 0 && e.path().extension() == ".safetensors" &&
        n > fs::path(best).filename().string())
      best = e.path().string();
  }
  return best;
}

TrainSummary train(const TrainConfig& config, const DataSpec& data, const TrainRunOptions& opt) {
  std::ostream& log = opt.log ? *opt.log : std::cout;
  const auto start = Clock::now();
  const fs::path run(opt.out);
  const std::string config_path = (run / "train_config.json").string();
  if (!opt.resume && fs::exists(config_path))
    throw Error(opt.out + ": already holds a training run (train_config.json); continue it with --resume " +
                opt.out + " or choose another --out");
  // Real scenes are read and planned before anything is written, so bad data leaves no run folder.
  std::vector<TrainableScene> real;
  for (const RealScene& r : data.real) {
    real.push_back(plan_trainable_scene(r.scene, r.gt, {}, config.model.fragments));
    log << "real scene " << r.scene << ": " << real.back().fragments.size() << " trainable fragments, "
        << real.back().gt.planes.size() << " GT planes" << std::endl;
  }
  fs::create_directories(run / "checkpoints");
  if (!opt.resume) write_file_atomically(config_path, run_json(config, data, opt).dump(2) + "\n");

  vk::Context ctx(host::with_host_shaders(opt.device));
  pipeline::PipelineModel model(config.model);
  model.materialize(ctx, config.seed);
  nn::AdamWOptions ao;
  ao.weight_decay = config.weight_decay;
  ao.clip.max_norm = config.clip_norm;
  ao.clip.track_norm = true;
  nn::AdamW adamw(model.arena(), ao);

  TrainSummary summary;
  if (!opt.resume && !opt.init.empty()) {
    if (opt.init_matching) {
      const nn::MatchingLoad m = nn::load_matching_checkpoint(opt.init, model.arena());
      log << "starting from " << opt.init << " (trained " << m.info.step << " steps): " << m.loaded
          << " tensors loaded, " << m.kept.size() << " freshly initialised" << std::endl;
      for (const std::string& k : m.kept) log << "  fresh: " << k << std::endl;
    } else {
      const nn::CheckpointInfo info = model.load(opt.init);
      log << "starting from " << opt.init << " (trained " << info.step << " steps)" << std::endl;
    }
  }
  if (opt.resume) {
    const std::string ckpt = newest_checkpoint(opt.out);
    if (ckpt.empty())
      throw Error(opt.out + ": no checkpoint to resume from (checkpoints/step_*.safetensors)");
    const nn::CheckpointInfo info = nn::load_checkpoint(ckpt, model.arena(), &adamw);
    summary.first_step = info.step;
    log << "resuming " << opt.out << " from " << ckpt << " (step " << info.step << ")" << std::endl;
  }
  const int64_t first = summary.first_step;
  const std::string loss_csv = (run / "loss.csv").string(), val_csv = (run / "val.csv").string();
  LossCurve curve = curve_until(loss_csv, kLossNames, first - 1);
  LossCurve val = curve_until(val_csv, kValNames, first);

  const std::vector<std::string> val_dirs =
      data.val_scenes > 0 ? prepare_val_scenes(ctx, data, (run / "val_scenes").string(), log)
                          : std::vector<std::string>{};
  const auto validate = [&](int64_t step) {
    if (val_dirs.empty()) return;
    const auto t0 = Clock::now();
    const ValidationResult r = validate_model(
        ctx, model, val_dirs, (run / "val" / ("step_" + std::to_string(step))).string(), config.seed);
    const double s = std::chrono::duration<double>(Clock::now() - t0).count();
    val.add(step,
            {r.geometry.fscore, r.geometry.prec, r.geometry.recall, r.segmentation.voi, r.segmentation.ri,
             r.segmentation.sc, r.geometry.acc, r.geometry.comp},
            0.0, s * 1e3);
    write_loss_curve_csv(val_csv, val);
    write_loss_curve_png((run / "val.png").string(), val,
                         "validation (" + std::to_string(val_dirs.size()) + " scenes)");
    char b[256];
    std::snprintf(b, sizeof b,
                  "validation at step %lld: F %.3f  prec %.3f  recall %.3f  VOI %.3f  RI %.3f  SC %.3f (%s)",
                  static_cast<long long>(step), r.geometry.fscore, r.geometry.prec, r.geometry.recall,
                  r.segmentation.voi, r.segmentation.ri, r.segmentation.sc, duration(s).c_str());
    log << b << std::endl;
  };
  // The network config with the run's provenance: what detect builds the model from.
  const auto info_at = [&](int64_t step) {
    nn::CheckpointInfo info;
    info.step = step;
    info.config = config.model.to_json();
    info.config["training"] = run_json(config, data, opt);
    return info;
  };
  const auto checkpoint = [&](int64_t step) {
    summary.checkpoint = (run / "checkpoints" / checkpoint_name(step)).string();
    nn::save_checkpoint(summary.checkpoint, model.arena(), &adamw, info_at(step));
  };

  const int64_t end =
      opt.stop_after_step > 0 ? std::min<int64_t>(config.steps, opt.stop_after_step) : config.steps;
  log << "training " << config.model_name << " for steps " << first << ".." << config.steps << " ("
      << model.arena().numel() << " parameters) on " << ctx.caps().name << "; run folder " << opt.out
      << std::endl;
  SampleLoader loader(
      opt.device, synth_sample_options(config, data),
      [&config, &data](int64_t i) { return sample_request(config, data, i); }, first, 2, std::move(real));
  double window_ms = 0;
  int window = 0, skipped = 0;
  int64_t step = first;
  const auto loop_start = Clock::now();
  for (; step < end; ++step) {
    const FragmentSample sample = loader.next();
    const double lr = learning_rate(config, step);
    const StepResult r = train_step(ctx, model, adamw, config, sample, step, lr);
    if (!r.updated) {
      ++skipped;
      log << "step " << step << ": non-finite loss on "
          << (sample.mesh_gt ? sample.real_scene : "synthetic scene " + std::to_string(sample.scene_seed))
          << "; no update made" << std::endl;
      if (skipped > 10) throw Error("training diverged: more than 10 steps with a non-finite loss");
    }
    window_ms += r.ms;
    ++window;
    curve.add(step, loss_row(r.terms, r.grad_norm), lr, r.ms);
    if ((step + 1) % config.log_every == 0 || step + 1 == end) {
      const double elapsed = std::chrono::duration<double>(Clock::now() - loop_start).count();
      const double per_step = elapsed / double(step + 1 - first);
      const auto row = loss_row(r.terms, r.grad_norm);
      char b[640];
      std::snprintf(b, sizeof b,
                    "step %lld/%lld  loss %.4f  occ %.3f  normal %.3f  offset %.3f  centre %.3f  class %.3f  "
                    "mask %.3f  dice %.3f  |grad| %.2f  | %lld voxels, %lld keys, %d planes, %lld tracks | "
                    "lr %.2e  %.2f s/step  "
                    "(forward %.2f [backbone %.2f, decoder %.2f], targets %.2f, loss+backward %.2f, update "
                    "%.2f)  data wait %.0f%%  ETA %s",
                    static_cast<long long>(step + 1), static_cast<long long>(config.steps), row[0], row[1],
                    row[2], row[3], row[4], row[5], row[6], row[7], row[8], static_cast<long long>(r.voxels),
                    static_cast<long long>(r.keys), r.gt_planes, static_cast<long long>(r.track_queries), lr,
                    window_ms / 1e3 / window, r.forward_ms / 1e3, r.backbone_ms / 1e3, r.decoder_ms / 1e3,
                    r.targets_ms / 1e3, r.backward_ms / 1e3, r.update_ms / 1e3,
                    100.0 * loader.waited_ms() / (elapsed * 1e3),
                    duration(per_step * double(end - step - 1)).c_str());
      log << b << std::endl;
      window_ms = 0;
      window = 0;
      write_loss_curve_csv(loss_csv, curve);
      write_loss_curve_png((run / "loss.png").string(), curve, "training loss (" + config.model_name + ")");
    }
    const int64_t done = step + 1;
    const bool out_of_time =
        opt.max_minutes > 0 &&
        std::chrono::duration<double>(Clock::now() - start).count() > opt.max_minutes * 60;
    if (done % config.checkpoint_every == 0 || done == end || out_of_time) checkpoint(done);
    if (config.validate_every > 0 && done % config.validate_every == 0 && done != config.steps)
      validate(done);
    if (out_of_time) {
      log << "stopping after " << opt.max_minutes << " min at step " << done << "; continue with --resume "
          << opt.out << std::endl;
      ++step;
      break;
    }
  }
  summary.last_step = step;
  summary.data_wait_ms = loader.waited_ms();
  if (step >= config.steps) {
    validate(step);
    nn::save_checkpoint((run / "model.safetensors").string(), model.arena(), nullptr, info_at(step));
    summary.finished = true;
    log << "wrote " << (run / "model.safetensors").string() << std::endl;
  }
  summary.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return summary;
}

}  // namespace uniplane::host::training
