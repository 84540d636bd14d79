// The learned part of the fragment pipeline (pipeline.h): PlanarRecon's 2D backbone (host/backbone
// MnasFpn) and the per-level sparse U-Net with its heads (host/volume_net SparseVoxelNet), in one module
// tree so one arena, one tape and one safetensors checkpoint cover both. Parameter names: the backbone's
// under "backbone2d." (PlanarRecon's state-dict prefix), the 3D network's under "fragment_net."
// ("fragment_net.sp_convs.<l>...", "fragment_net.occ_preds.<l>...", "fragment_net.normal_pred..."), the
// plane decoder's under "plane_decoder." ("plane_decoder.query_feat.weight", ...; host/decoder).
#pragma once

#include <nlohmann/json.hpp>
#include <string>

#include "engine/nn/checkpoint.h"
#include "engine/nn/module.h"
#include "host/backbone/mnasnet_fpn.h"
#include "host/decoder/plane_decoder.h"
#include "host/fragments/fragment_config.h"
#include "host/volume_net/coarse_to_fine.h"
#include "host/volume_net/sparse_unet.h"

namespace uniplane::pipeline {

struct PipelineConfig {
  backbone::MnasFpnConfig backbone = backbone::MnasFpnConfig::small();
  volume_net::SparseUNetConfig volume = volume_net::SparseUNetConfig::paper();
  // Strides, keep threshold, min views, sampling conventions. caps and seed are set per run (pipeline.h
  // RunOptions), so those two fields are ignored here.
  volume_net::CoarseToFineOptions coarse_to_fine;
  // The plane decoder; its embedding_channels must be the U-Net's embedding head width.
  decoder::PlaneDecoderConfig decoder = decoder::PlaneDecoderConfig::small();
  // Keyframes and fragment volumes the network was trained on (volume size, voxel edge, views per fragment):
  // inference cuts videos the same way unless told otherwise.
  host::FragmentConfig fragments;
  // Each level input also carries the mean and std over the views of the raw, gain-normalised colours
  // (host/pipeline/photo_consistency.h): 6 more input channels per level. JSON "photo_consistency",
  // written only when true (configs without it, such as older checkpoints', read as false).
  bool photo_consistency = false;

  // The U-Net's level inputs follow from the backbone (2·C + 2 at level 0, c4(l−1) + 2·C + 2 after,
  // + 6 each with photo_consistency);
  // throws Error when volume.input_channels disagree, or the levels and strides do not match.
  void validate(const std::string& source) const;
  // {"backbone": {...}, "volume": {...}, "decoder": {...}, "fragments": {...}[, "photo_consistency": true]};
  // the coarse-to-fine options
  // are the defaults; a missing "fragments" is FragmentConfig's defaults. An optional "preset": NAME starts
  // from that preset: backbone / volume / decoder then replace its sections whole, "fragments" changes only
  // the fields it names.
  nlohmann::json to_json() const;
  static PipelineConfig from_json(const nlohmann::json& j, const std::string& source);
  // "paper": PlanarRecon's full MNASNet at 640x480 and U-Net with the paper decoder (hidden 256, 9 layers,
  // 100 queries), 96³ fragments at 4 cm; "small": the small backbone (320x240) with the paper U-Net and the
  // small decoder, PlanarRecon's 96³ fragments at 4 cm; "cpu": what trains on a few CPU cores in hours: a
  // half-width MNASNet at 128x96, a half-width U-Net, a small decoder, 48³ fragments at 8 cm; "tiny": a 64x48
  // backbone with the tiny U-Net (its input channels derived) and a tiny decoder, for tests (PlanarRecon's
  // fragments: the volume does not change the network, and tests of whole videos keep their fragment counts).
  static PipelineConfig preset(const std::string& name);
  // A preset name or the path of a JSON file holding the config.
  static PipelineConfig load(const std::string& name_or_path);
};

// The level-input channels the U-Net needs behind this backbone (see PipelineConfig::validate).
std::vector<int64_t> level_input_channels(const backbone::MnasFpnConfig& backbone,
                                          const volume_net::SparseUNetConfig& volume,
                                          bool photo_consistency = false);

class PipelineModel : public nn::Module {
 public:
  explicit PipelineModel(const PipelineConfig& config);  // validates; call materialize() before use

  const PipelineConfig& config() const { return config_; }
  const backbone::MnasFpn& backbone() const { return *backbone_; }
  const volume_net::SparseVoxelNet& volume() const { return *volume_; }
  const decoder::PlaneDecoder& decoder() const { return *decoder_; }

  // Parameters and buffers (backbone running statistics) from / to a safetensors checkpoint
  // (engine/nn/checkpoint.h; the config goes in the metadata). The model must be materialised.
  nn::CheckpointInfo load(const std::string& path);
  void save(const std::string& path, uint64_t step = 0) const;

 private:
  PipelineConfig config_;
  backbone::MnasFpn* backbone_;
  volume_net::SparseVoxelNet* volume_;
  decoder::PlaneDecoder* decoder_;
};

}  // namespace uniplane::pipeline
