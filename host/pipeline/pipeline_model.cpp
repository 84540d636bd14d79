#include "host/pipeline/pipeline_model.h"

#include "engine/util/error.h"

namespace uniplane::pipeline {

PipelineModel::PipelineModel(const PipelineConfig& config) : config_(config) {
  config_.validate("pipeline model");
  backbone_ = &add_module<backbone::MnasFpn>("backbone2d", config_.backbone);
  volume_ = &add_module<volume_net::SparseVoxelNet>("fragment_net", config_.volume);
  decoder_ = &add_module<decoder::PlaneDecoder>("plane_decoder", config_.decoder);
}

nn::CheckpointInfo PipelineModel::load(const std::string& path) {
  return nn::load_checkpoint(path, arena(), nullptr);
}

void PipelineModel::save(const std::string& path, uint64_t step) const {
  nn::CheckpointInfo info;
  info.step = int64_t(step);
  info.config = config_.to_json();
  nn::save_checkpoint(path, arena(), nullptr, info);
}

}  // namespace uniplane::pipeline
