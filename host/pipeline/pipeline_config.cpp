// PipelineConfig (declared in pipeline_model.h): apart from the model so that the config readers (and
// their fuzz target) link without the network, the engine's ops and the Vulkan runtime.
#include <fstream>

#include "engine/util/error.h"
#include "engine/util/input_limits.h"
#include "host/pipeline/pipeline_model.h"

namespace uniplane::pipeline {

std::vector<int64_t> level_input_channels(const backbone::MnasFpnConfig& backbone,
                                          const volume_net::SparseUNetConfig& volume,
                                          bool photo_consistency) {
  const auto d = backbone.depths();
  const int64_t maps[3] = {d[4], d[3], d[2]};  // channels of the 1/16, 1/8, 1/4 maps
  std::vector<int64_t> in;
  for (size_t l = 0; l < volume.levels() && l < 3; ++l)
    in.push_back((l == 0 ? 0 : volume.level_widths(l - 1)[4]) + 2 * maps[l] + 2 +
                 (photo_consistency ? 6 : 0));
  return in;
}

void PipelineConfig::validate(const std::string& source) const {
  backbone.validate(source + " backbone");
  volume.validate(source + " volume");
  if (volume.levels() != 3 || coarse_to_fine.strides.size() != 3)
    throw Error(source + ": the pipeline has three levels (backbone maps at 1/16, 1/8, 1/4); the U-Net has " +
                std::to_string(volume.levels()) + " and the strides " +
                std::to_string(coarse_to_fine.strides.size()));
  if (backbone.width % 16 != 0 || backbone.height % 16 != 0)
    throw Error(source + ": the backbone's input size must be a multiple of 16, got " +
                std::to_string(backbone.width) + "x" + std::to_string(backbone.height));
  const auto want = level_input_channels(backbone, volume, photo_consistency);
  if (volume.input_channels != want) {
    std::string w;
    for (int64_t c : want) w += (w.empty() ? "" : ", ") + std::to_string(c);
    throw Error(source + ": the U-Net's input_channels must be [" + w +
                "] behind this backbone (2·C + 2 at level 0, c4 of the level before + 2·C + 2 after" +
                (photo_consistency ? ", + 6 each for photo_consistency)" : ")"));
  }
  decoder.validate(source + " decoder");
  decoder.check_unet(volume, source + " decoder");
}

nlohmann::json PipelineConfig::to_json() const {
  nlohmann::json f;
  host::to_json(f, fragments);
  nlohmann::json j = {{"backbone", backbone.to_json()},
                      {"volume", volume.to_json()},
                      {"decoder", decoder.to_json()},
                      {"fragments", f}};
  if (photo_consistency) j["photo_consistency"] = true;
  return j;
}

PipelineConfig PipelineConfig::from_json(const nlohmann::json& j, const std::string& source) {
  if (!j.is_object()) throw Error(source + ": the pipeline config must be a JSON object");
  // A preset first, whatever the key order: the other sections then replace its sections, and
  // "fragments" changes only the fields it names.
  PipelineConfig c;
  if (j.contains("preset")) {
    if (!j.at("preset").is_string()) throw Error(source + ": \"preset\" must be a preset's name");
    c = preset(j.at("preset").get<std::string>());
  }
  for (const auto& [key, value] : j.items()) {
    if (key == "preset")
      continue;
    else if (key == "backbone")
      c.backbone = backbone::MnasFpnConfig::from_json(value, source + " backbone");
    else if (key == "volume")
      c.volume = volume_net::SparseUNetConfig::from_json(value, source + " volume");
    else if (key == "decoder")
      c.decoder = decoder::PlaneDecoderConfig::from_json(value, source + " decoder");
    else if (key == "photo_consistency") {
      if (!value.is_boolean()) throw Error(source + ": \"photo_consistency\" must be true or false");
      c.photo_consistency = value.get<bool>();
    } else if (key == "training")
      continue;  // provenance of trained weights (train config, data, command): read by people, not here
    else if (key == "fragments")
      try {
        host::from_json(value, c.fragments);
        host::validate(c.fragments);
      } catch (const Error& e) {
        throw Error(source + " fragments: " + e.what());
      }
    else
      throw Error(source + ": unknown field \"" + key +
                  "\" (preset, backbone, volume, decoder, fragments, photo_consistency, training)");
  }
  // Level inputs the config does not spell out follow from the backbone (as the presets derive them).
  if (!(j.contains("volume") && j.at("volume").is_object() && j.at("volume").contains("input_channels")))
    c.volume.input_channels = level_input_channels(c.backbone, c.volume, c.photo_consistency);
  c.validate(source);
  return c;
}

PipelineConfig PipelineConfig::preset(const std::string& name) {
  PipelineConfig c;
  if (name == "small") {
    c.backbone = backbone::MnasFpnConfig::small();
    c.volume = volume_net::SparseUNetConfig::paper();
  } else if (name == "paper") {
    // PlanarRecon's input and networks with UniPlane's decoder (Mask2Former's COCO sizes, 100 queries).
    c.backbone = backbone::MnasFpnConfig::paper();
    c.volume = volume_net::SparseUNetConfig::paper();
    c.decoder = decoder::PlaneDecoderConfig::paper();
  } else if (name == "cpu") {
    c.backbone = backbone::MnasFpnConfig{0.5, 96, 128};
    c.volume.widths = {16, 32, 64, 48, 48};
    c.volume.ratios = {1.0, 0.5, 0.5};
    c.volume.embedding_channels = 16;
    c.decoder.hidden = 64;
    c.decoder.heads = 4;
    c.decoder.layers = 3;
    c.decoder.queries = 24;
    c.decoder.ffn = 128;
    c.decoder.key_cap = 8192;
    c.fragments.volume_voxels = {48, 48, 48};
    c.fragments.voxel_size_m = 0.08;
  } else if (name == "tiny") {
    c.backbone = backbone::MnasFpnConfig{0.25, 48, 64};
    c.volume = volume_net::SparseUNetConfig::tiny();
    c.decoder.hidden = 24;
    c.decoder.heads = 2;
    c.decoder.layers = 2;
    c.decoder.queries = 8;
    c.decoder.ffn = 32;
    c.decoder.key_cap = 2048;
  } else {
    throw Error("pipeline config: unknown preset '" + name + "' (choose paper, small, cpu or tiny)");
  }
  c.volume.input_channels = level_input_channels(c.backbone, c.volume);
  c.decoder.embedding_channels = c.volume.embedding_channels;
  c.validate("pipeline preset " + name);
  return c;
}

PipelineConfig PipelineConfig::load(const std::string& name_or_path) {
  if (name_or_path == "paper" || name_or_path == "small" || name_or_path == "cpu" || name_or_path == "tiny")
    return preset(name_or_path);
  limits::check_file_size(name_or_path, limits::kMaxJsonFileBytes, "the size of a JSON config");
  std::ifstream in(name_or_path);
  if (!in)
    throw Error("pipeline config: cannot open '" + name_or_path +
                "' (or use a preset: paper, small, cpu, tiny)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const nlohmann::json::parse_error& e) {
    throw Error("pipeline config: " + name_or_path + ": " + e.what());
  }
  return from_json(j, name_or_path);
}

}  // namespace uniplane::pipeline
