// The JSON config files (pipeline, backbone inside it, sparse U-Net, plane decoder, fragments, training
// config, data spec, a training run's train_config.json): the input is written as a file and read by
// every loader, each through its own file entry point, as `--config` / `--data` / `--resume` read them.
#include "host/decoder/plane_decoder_config.h"
#include "host/fragments/fragment_config.h"
#include "host/pipeline/pipeline_model.h"
#include "host/training/train_config.h"
#include "host/volume_net/sparse_unet_config.h"
#include "tests/fuzz/fuzz_support.h"

using uniplane::fuzz::refused_or_ok;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  namespace training = uniplane::host::training;
  const fs::path run = uniplane::fuzz::scratch_dir() / "run";
  fs::create_directories(run);
  const std::string path = (run / "train_config.json").string();
  uniplane::fuzz::write_file(path, uniplane::fuzz::as_text(data, size));
  refused_or_ok(path, [&] { uniplane::pipeline::PipelineConfig::load(path); });
  refused_or_ok(path, [&] { uniplane::volume_net::load_sparse_unet_config(path); });
  refused_or_ok(path, [&] { uniplane::decoder::load_plane_decoder_config(path); });
  refused_or_ok(path, [&] { uniplane::host::load_fragment_config(path); });
  refused_or_ok(path, [&] { training::TrainConfig::load(path); });
  refused_or_ok(path, [&] { training::DataSpec::load(path); });
  refused_or_ok(path, [&] { training::read_run_config(run.string()); });
  return 0;
}
