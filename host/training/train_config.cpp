#include "host/training/train_config.h"

#include <cmath>
#include <fstream>
#include <numbers>
#include <vector>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"
#include "host/synth/scene_writer.h"

namespace uniplane::host::training {

namespace {

nlohmann::json parse_file(const std::string& path, const std::string& what) {
  limits::check_file_size(path, limits::kMaxJsonFileBytes, "the size of a JSON config");
  std::ifstream in(path);
  if (!in) throw Error(what + ": cannot open '" + path + "'");
  try {
    return nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
}

// Reads j[key] into v when present; the type must match (integers for integral fields).
template <typename T>
void read(const nlohmann::json& j, const std::string& source, const char* key, T& v) {
  if (!j.contains(key)) return;
  const nlohmann::json& e = j.at(key);
  bool ok;
  if constexpr (std::is_same_v<T, bool>)
    ok = e.is_boolean();
  else if constexpr (std::is_integral_v<T>)
    ok = e.is_number_integer() && (std::is_signed_v<T> || e.get<int64_t>() >= 0);
  else
    ok = e.is_number();
  if (!ok)
    throw Error(source + ": \"" + key + "\" must be " +
                (std::is_same_v<T, bool> ? "true or false"
                 : std::is_integral_v<T> ? (std::is_signed_v<T> ? "an integer" : "a non-negative integer")
                                         : "a number"));
  v = e.get<T>();
}

void check_fields(const nlohmann::json& j, const std::string& source, const std::vector<const char*>& known) {
  if (!j.is_object()) throw Error(source + ": must be a JSON object");
  for (const auto& [key, value] : j.items()) {
    bool found = false;
    std::string list;
    for (const char* k : known) {
      found = found || key == k;
      list += (list.empty() ? "" : ", ") + std::string(k);
    }
    if (!found) throw Error(source + ": unknown field \"" + key + "\" (" + list + ")");
  }
}

// A section of named scalar fields, each listed once by its visitor (JSON name, member), so writing, the
// unknown-field check and reading cannot drift apart.
template <typename T, typename Visit>
nlohmann::json section_json(const T& o, Visit visit) {
  nlohmann::json j = nlohmann::json::object();
  visit(o, [&](const char* key, const auto& v) { j[key] = v; });
  return j;
}

template <typename T, typename Visit>
T section_from(const nlohmann::json& j, const std::string& source, T o, Visit visit) {
  std::vector<const char*> known;
  visit(o, [&](const char* key, auto&) { known.push_back(key); });
  check_fields(j, source, known);
  visit(o, [&](const char* key, auto& v) { read(j, source, key, v); });
  return o;
}

const auto augment_fields = [](auto& a, auto&& field) {
  field("enabled", a.enabled);
  field("max_yaw_deg", a.max_yaw_deg);
  field("max_shift_m", a.max_shift_m);
  field("brightness", a.brightness);
  field("contrast", a.contrast);
  field("saturation", a.saturation);
};

const auto loss_fields = [](auto& l, auto&& field) {
  field("occupancy", l.occupancy_weight);
  field("occupancy_pos_factor", l.occupancy_pos_factor);
  field("normal", l.normal_weight);
  field("offset", l.offset_weight);
  field("center", l.center_weight);
  field("class", l.class_weight);
  field("mask", l.mask_weight);
  field("dice", l.dice_weight);
  field("no_object", l.no_object_weight);
  field("match_samples", l.match.num_samples);
};

nlohmann::json augment_json(const AugmentOptions& a) {
  return section_json(a, augment_fields);
}

AugmentOptions augment_from(const nlohmann::json& j, const std::string& source) {
  return section_from(j, source, AugmentOptions{}, augment_fields);
}

nlohmann::json loss_json(const LossOptions& l) {
  return section_json(l, loss_fields);
}

LossOptions loss_from(const nlohmann::json& j, const std::string& source) {
  LossOptions l = section_from(j, source, LossOptions{}, loss_fields);
  l.match.class_weight = l.class_weight;
  l.match.mask_weight = l.mask_weight;
  l.match.dice_weight = l.dice_weight;
  return l;
}

}  // namespace

nlohmann::json TrainConfig::to_json() const {
  // The whole network config (a preset's fragments may be overridden by its training preset), named.
  nlohmann::json j = {{"model", model.to_json()},
                      {"model_name", model_name},
                      {"steps", steps},
                      {"lr", lr},
                      {"warmup_steps", warmup_steps},
                      {"final_lr_fraction", final_lr_fraction},
                      {"weight_decay", weight_decay},
                      {"clip_norm", clip_norm},
                      {"caps", caps},
                      {"keep_by_truth", keep_by_truth},
                      {"train_key_threshold", train_key_threshold},
                      {"pair_fraction", pair_fraction},
                      {"log_every", log_every},
                      {"checkpoint_every", checkpoint_every},
                      {"validate_every", validate_every},
                      {"augment", augment_json(augment)},
                      {"loss", loss_json(loss)},
                      {"seed", seed}};
  return j;
}

TrainConfig TrainConfig::from_json(const nlohmann::json& j, const std::string& source) {
  check_fields(j, source,
               {"model", "model_name", "steps", "lr", "warmup_steps", "final_lr_fraction", "weight_decay",
                "clip_norm", "caps", "keep_by_truth", "train_key_threshold", "pair_fraction", "log_every",
                "checkpoint_every", "validate_every", "augment", "loss", "seed"});
  TrainConfig c;
  if (j.contains("model")) {
    const nlohmann::json& m = j.at("model");
    if (m.is_string()) {
      c.model_name = m.get<std::string>();
      c.model = pipeline::PipelineConfig::preset(c.model_name);
    } else {
      c.model_name = "custom";
      c.model = pipeline::PipelineConfig::from_json(m, source + " model");
    }
  }
  if (j.contains("model_name")) {
    if (!j.at("model_name").is_string()) throw Error(source + ": \"model_name\" must be a string");
    c.model_name = j.at("model_name").get<std::string>();
  }
  read(j, source, "steps", c.steps);
  read(j, source, "lr", c.lr);
  read(j, source, "warmup_steps", c.warmup_steps);
  read(j, source, "final_lr_fraction", c.final_lr_fraction);
  read(j, source, "weight_decay", c.weight_decay);
  read(j, source, "clip_norm", c.clip_norm);
  if (j.contains("caps")) {
    const auto& caps = j.at("caps");
    if (!caps.is_array()) throw Error(source + ": \"caps\" must be an array of integers, one per level");
    c.caps.clear();
    for (const auto& e : caps) {
      if (!e.is_number_integer() || e.get<int64_t>() < 1)
        throw Error(source + ": \"caps\" must hold positive integers");
      c.caps.push_back(e.get<int64_t>());
    }
  }
  read(j, source, "keep_by_truth", c.keep_by_truth);
  read(j, source, "train_key_threshold", c.train_key_threshold);
  read(j, source, "pair_fraction", c.pair_fraction);
  read(j, source, "log_every", c.log_every);
  read(j, source, "checkpoint_every", c.checkpoint_every);
  read(j, source, "validate_every", c.validate_every);
  if (j.contains("augment")) c.augment = augment_from(j.at("augment"), source + " augment");
  if (j.contains("loss")) c.loss = loss_from(j.at("loss"), source + " loss");
  read(j, source, "seed", c.seed);
  c.validate(source);
  return c;
}

TrainConfig TrainConfig::load(const std::string& name_or_path) {
  if (name_or_path == "cpu" || name_or_path == "tiny" || name_or_path == "small") {
    TrainConfig c;
    c.model_name = name_or_path;
    c.model = pipeline::PipelineConfig::preset(name_or_path);
    // The centre offsets are metres (up to the fragment's size) under an MSE: at weight 1 they would
    // outweigh every other term; the plane decoder, not the centres, groups voxels into planes here.
    c.loss.center_weight = 0.2f;
    if (name_or_path == "tiny") {  // seconds per run: 3-view fragments of 24³ voxels at 16 cm
      c.model.fragments.volume_voxels = {24, 24, 24};
      c.model.fragments.voxel_size_m = 0.16;
      c.model.fragments.views_per_fragment = 3;
      c.steps = 20;
      c.warmup_steps = 2;
      c.log_every = 1;
      c.checkpoint_every = 10;
      c.validate_every = 0;
    }
    c.validate("train preset " + name_or_path);
    return c;
  }
  return from_json(parse_file(name_or_path, "train config"), name_or_path);
}

void TrainConfig::validate(const std::string& source) const {
  const auto bad = [&](const std::string& rule) { throw Error(source + ": " + rule); };
  if (steps < 1) bad("\"steps\" must be >= 1");
  if (!(lr > 0) || !std::isfinite(lr)) bad("\"lr\" must be a positive number");
  if (warmup_steps < 0) bad("\"warmup_steps\" must be >= 0");
  if (!(final_lr_fraction >= 0 && final_lr_fraction <= 1)) bad("\"final_lr_fraction\" must be in [0, 1]");
  if (!(weight_decay >= 0)) bad("\"weight_decay\" must be >= 0");
  if (!(clip_norm >= 0)) bad("\"clip_norm\" must be >= 0 (0: no clipping)");
  if (!caps.empty() && caps.size() != model.coarse_to_fine.strides.size())
    bad("\"caps\" needs one entry per level (" + std::to_string(model.coarse_to_fine.strides.size()) + ")");
  if (!(train_key_threshold >= 0 && train_key_threshold < 1))
    bad("\"train_key_threshold\" must be in [0, 1)");
  if (!(pair_fraction >= 0 && pair_fraction <= 1)) bad("\"pair_fraction\" must be in [0, 1]");
  if (log_every < 1) bad("\"log_every\" must be >= 1");
  if (checkpoint_every < 1) bad("\"checkpoint_every\" must be >= 1");
  if (validate_every < 0) bad("\"validate_every\" must be >= 0 (0: only at the end)");
  if (augment.max_yaw_deg < 0 || augment.max_shift_m < 0 || augment.brightness < 0 ||
      augment.brightness >= 1 || augment.contrast < 0 || augment.contrast >= 1 || augment.saturation < 0 ||
      augment.saturation >= 1)
    bad("augment: ranges must be >= 0 and the colour factors below 1");
}

std::vector<uint64_t> DataSpec::val_scene_seeds() const {
  std::vector<uint64_t> s;
  for (int i = 0; i < val_scenes; ++i) s.push_back(synth::scene_seed(val_seed, i));
  return s;
}

nlohmann::json DataSpec::to_json() const {
  nlohmann::json r = nlohmann::json::array();
  for (const RealScene& x : real) r.push_back({{"scene", x.scene}, {"gt", x.gt}});
  return {{"train_seed", train_seed},
          {"train_scenes", train_scenes},
          {"scene_frames", scene_frames},
          {"val_seed", val_seed},
          {"val_scenes", val_scenes},
          {"val_frames", val_frames},
          {"val_width", val_width},
          {"val_height", val_height},
          {"photos", photos},
          {"real", r},
          {"real_fraction", real_fraction}};
}

DataSpec DataSpec::from_json(const nlohmann::json& j, const std::string& source) {
  check_fields(j, source,
               {"train_seed", "train_scenes", "scene_frames", "val_seed", "val_scenes", "val_frames",
                "val_width", "val_height", "photos", "real", "real_fraction"});
  DataSpec d;
  read(j, source, "train_seed", d.train_seed);
  read(j, source, "train_scenes", d.train_scenes);
  read(j, source, "scene_frames", d.scene_frames);
  read(j, source, "val_seed", d.val_seed);
  read(j, source, "val_scenes", d.val_scenes);
  read(j, source, "val_frames", d.val_frames);
  read(j, source, "val_width", d.val_width);
  read(j, source, "val_height", d.val_height);
  read(j, source, "photos", d.photos);
  read(j, source, "real_fraction", d.real_fraction);
  if (j.contains("real")) {
    const nlohmann::json& r = j.at("real");
    if (!r.is_array()) throw Error(source + ": \"real\" must be an array of {\"scene\": DIR, \"gt\": DIR}");
    for (const auto& e : r) {
      if (!e.is_object() || !e.contains("scene") || !e.contains("gt") || !e.at("scene").is_string() ||
          !e.at("gt").is_string() || e.size() != 2)
        throw Error(source + ": every \"real\" entry must be {\"scene\": DIR, \"gt\": DIR}");
      d.real.push_back({e.at("scene").get<std::string>(), e.at("gt").get<std::string>()});
    }
  }
  d.validate(source);
  return d;
}

DataSpec DataSpec::load(const std::string& name_or_path) {
  if (name_or_path == "synth") {
    DataSpec d;
    d.validate("data synth");
    return d;
  }
  return from_json(parse_file(name_or_path, "data spec"), name_or_path);
}

void DataSpec::validate(const std::string& source) const {
  const auto bad = [&](const std::string& rule) { throw Error(source + ": " + rule); };
  if (train_scenes < 1) bad("\"train_scenes\" must be >= 1");
  if (train_seed + uint64_t(train_scenes) < train_seed) bad("the training seed range overflows 64 bits");
  if (scene_frames < 2) bad("\"scene_frames\" must be >= 2");
  if (val_scenes < 0) bad("\"val_scenes\" must be >= 0");
  if (val_frames < 2) bad("\"val_frames\" must be >= 2");
  if (val_width < 16 || val_height < 16) bad("the validation images must be at least 16x16");
  // The stated input limits (engine/util/input_limits.h): frames per scene, image sides and pixels, and the
  // validation scenes' count (each is written, reconstructed and scored at every validation).
  const auto limit = [&](const char* field, uint64_t v, uint64_t max) {
    if (v > max) throw limits::input_limit_error(source, std::string("\"") + field + "\"", v, max);
  };
  limit("scene_frames", uint64_t(scene_frames), limits::kMaxFramesPerScene);
  limit("val_frames", uint64_t(val_frames), limits::kMaxFramesPerScene);
  limit("val_scenes", uint64_t(val_scenes), limits::kMaxValidationScenes);
  limit("val_width", uint64_t(val_width), limits::kMaxImageSide);
  limit("val_height", uint64_t(val_height), limits::kMaxImageSide);
  limit("val_width x val_height", uint64_t(val_width) * uint64_t(val_height), limits::kMaxImagePixels);
  if (!(real_fraction >= 0 && real_fraction <= 1)) bad("\"real_fraction\" must be in [0, 1]");
  if (real_fraction > 0 && real.empty()) bad("\"real_fraction\" > 0 needs \"real\" scenes");
  for (uint64_t s : val_scene_seeds())
    if (s >= train_seed && s - train_seed < uint64_t(train_scenes))
      bad("validation scene seed " + std::to_string(s) + " lies in the training range [" +
          std::to_string(train_seed) + ", " + std::to_string(train_seed + uint64_t(train_scenes)) +
          "): validation scenes must never be trained on");
}

RunConfig read_run_config(const std::string& run_dir) {
  const std::string path = run_dir + "/train_config.json";
  const nlohmann::json j = parse_file(path, "training run (not a training run folder)");
  if (!j.is_object() || !j.contains("train") || !j.contains("data"))
    throw Error(path + ": needs \"train\" and \"data\" (written by uniplane train)");
  RunConfig r;
  r.train = TrainConfig::from_json(j.at("train"), path + " train");
  r.data = DataSpec::from_json(j.at("data"), path + " data");
  r.command = j.value("command", std::string());
  r.init = j.value("init", std::string());
  return r;
}

double learning_rate(const TrainConfig& c, int64_t step) {
  if (step < c.warmup_steps) return c.lr * double(step + 1) / double(c.warmup_steps + 1);
  const double span = double(std::max<int64_t>(1, c.steps - c.warmup_steps));
  const double t = std::min(1.0, double(step - c.warmup_steps) / span);
  const double f =
      c.final_lr_fraction + (1 - c.final_lr_fraction) * 0.5 * (1 + std::cos(std::numbers::pi * t));
  return c.lr * f;
}

}  // namespace uniplane::host::training
