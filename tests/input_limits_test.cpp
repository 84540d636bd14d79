// The stated input limits (engine/util/input_limits.h): one input just past each limit a test can make in
// a moment (sizes by sparse files; counts by small rows), read by the reader that checks it, must end in
// the Error that names the file, the rule and the limit.
#include <gtest/gtest.h>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <string>

#include "engine/nn/safetensors.h"
#include "engine/util/error.h"
#include "engine/util/input_limits.h"
#include "host/batch/batch_manifest.h"
#include "host/export/planes_json.h"
#include "host/export/ply_reader.h"
#include "host/fragments/fragment_config.h"
#include "host/io/camera_files.h"
#include "host/io/image_files.h"
#include "host/io/layout_readers.h"
#include "host/pipeline/pipeline_model.h"
#include "host/training/train_config.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
namespace limits = uniplane::limits;
using uniplane::test::TempDir;

// Runs `f`; it must throw uniplane::Error whose message holds every one of `parts`.
void expect_error(const std::function<void()>& f, std::initializer_list<std::string> parts) {
  try {
    f();
  } catch (const uniplane::Error& e) {
    const std::string what = e.what();
    for (const std::string& p : parts)
      EXPECT_NE(what.find(p), std::string::npos) << "'" << p << "' not in: " << what;
    return;
  }
  ADD_FAILURE() << "no Error thrown";
}

void write(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// A file of `bytes` zeros without writing them (sparse): only its size matters to the limit.
void sized_file(const std::string& path, uint64_t bytes) {
  write(path, "");
  fs::resize_file(path, bytes);
}

TEST(InputLimits, TextFilesPastTheSizeLimit) {
  TempDir dir("text");
  const std::string pose = dir / "pose.txt";
  sized_file(pose, limits::kMaxTextFileBytes + 1);
  expect_error(
      [&] { uniplane::host::read_pose_file(pose); },
      {pose, "the size of a text input (bytes) is 67108865", "over the limit of 67108864", "input_limits.h"});
  const std::string manifest = dir / "scenes.txt";
  sized_file(manifest, limits::kMaxTextFileBytes + 1);
  expect_error([&] { uniplane::host::read_batch_manifest(manifest); },
               {manifest, "the size of the batch manifest", "over the limit of 67108864"});
}

TEST(InputLimits, ManifestPastTheEntryLimit) {
  TempDir dir("manifest");
  fs::create_directories(dir.path() / "s");
  std::string text;
  for (uint64_t i = 0; i <= limits::kMaxManifestEntries; ++i) text += "s\n";
  const std::string manifest = dir / "scenes.txt";
  write(manifest, text);
  expect_error(
      [&] { uniplane::host::read_batch_manifest(manifest); },
      {manifest, "the number of entries of the batch manifest is 1048577", "over the limit of 1048576"});
}

TEST(InputLimits, TumListPastTheFrameLimit) {
  TempDir dir("tum");
  std::string text;
  text.reserve(size_t(limits::kMaxFramesPerScene + 1) * 6);
  for (uint64_t i = 0; i <= limits::kMaxFramesPerScene; ++i) text += "1 a.p\n";
  write(dir / "rgb.txt", text);
  write(dir / "groundtruth.txt", "1 0 0 0 0 0 0 1\n");
  uniplane::host::SceneReadOptions options;
  options.tum_camera = "default";
  const std::string list = dir / "rgb.txt";
  expect_error([&] { uniplane::host::read_tum_folder(dir.path(), options); },
               {list, "the number of entries is 1000001", "over the limit of 1000000"});
}

TEST(InputLimits, ImagePastTheSideLimit) {
  TempDir dir("image");
  const std::string path = dir / "wide.png";
  ASSERT_TRUE(cv::imwrite(path, cv::Mat(1, limits::kMaxImageSide + 1, CV_8UC3, cv::Scalar(1, 2, 3))));
  expect_error([&] { uniplane::host::read_color_image(path); },
               {path, "the colour image's larger side (pixels) is 16385", "over the limit of 16384"});
}

TEST(InputLimits, PlyPastItsLimits) {
  TempDir dir("ply");
  const std::string big = dir / "big.ply";
  sized_file(big, limits::kMaxPlyFileBytes + 1);
  expect_error([&] { uniplane::host::read_ply(big); },
               {big, "the size of a PLY file", "over the limit of 4294967296"});

  const std::string head = "ply\nformat ascii 1.0\n";
  expect_error(
      [&] {
        uniplane::host::parse_ply(head +
                                      "element vertex 134217729\nproperty float x\nproperty float y\n"
                                      "property float z\nend_header\n",
                                  "m.ply");
      },
      {"m.ply", "the vertex count is 134217729", "over the limit of 134217728"});
  expect_error(
      [&] { uniplane::host::parse_ply(head + std::string(limits::kMaxPlyHeaderBytes, 'c') + "\n", "h.ply"); },
      {"h.ply", "the PLY header's size", "over the limit of 1048576"});
  // One face of 1025 corners (the file holds all of them).
  std::string face = "1025";
  for (int i = 0; i < 1025; ++i) face.append(" ").append(std::to_string(i % 3));
  expect_error(
      [&] {
        uniplane::host::parse_ply(
            head +
                "element vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                "element face 1\nproperty list int int vertex_indices\nend_header\n"
                "0 0 0\n1 0 0\n0 1 0\n" +
                face + "\n",
            "f.ply");
      },
      {"f.ply", "face 0 list length is 1025", "over the limit of 1024"});
}

std::string safetensors_of(const std::string& json, size_t data_bytes) {
  std::string header = json;
  header.append((8 - header.size() % 8) % 8, ' ');
  std::string out(8, '\0');
  const uint64_t n = header.size();
  std::memcpy(out.data(), &n, 8);
  return out + header + std::string(data_bytes, '\0');
}

TEST(InputLimits, SafetensorsPastItsLimits) {
  namespace nn = uniplane::nn;
  expect_error(
      [] {
        nn::decode_safetensors(
            safetensors_of(R"({"a": {"dtype": "U8", "shape": [1,1,1,1,1,1,1,1,1], "data_offsets": [0, 1]}})",
                           1),
            "r.safetensors");
      },
      {"r.safetensors", "tensor 'a': the rank is 9", "over the limit of 8"});
  expect_error(
      [] {
        nn::decode_safetensors(
            safetensors_of(R"({"a": {"dtype": "U8", "shape": [0, 4294967297], "data_offsets": [0, 0]}})", 0),
            "d.safetensors");
      },
      {"d.safetensors", "tensor 'a': a dimension is 4294967297", "over the limit of 4294967296"});
  // 2^31 · 2^30 F64 elements: 2^64 bytes, which wrapped to 0 in the size check before.
  expect_error(
      [] {
        nn::decode_safetensors(
            safetensors_of(
                R"({"a": {"dtype": "F64", "shape": [2147483648, 1073741824], "data_offsets": [0, 0]}})", 0),
            "w.safetensors");
      },
      {"w.safetensors", "overflows"});
  TempDir dir("safetensors");
  const std::string big = dir / "big.safetensors";
  sized_file(big, limits::kMaxSafetensorsFileBytes + 1);
  expect_error([&] { nn::load_safetensors(big); }, {big, "over the limit of 17179869184"});
}

TEST(InputLimits, PlanesJsonPastItsLimits) {
  std::string planes = R"({"planes": [)";
  for (uint64_t i = 0; i <= limits::kMaxPlanes; ++i)
    planes += std::string(i ? "," : "") + R"({"id": 0, "normal": [0, 0, 1], "offset": 0})";
  planes += "]}";
  expect_error([&] { uniplane::host::parse_planes_json(planes, "p.json"); },
               {"p.json", "the number of planes is 65537", "over the limit of 65536"});
  std::string loop = R"({"planes": [{"id": 0, "normal": [0, 0, 1], "offset": 0, "polygons": [[)";
  for (uint64_t i = 0; i <= limits::kMaxPlanePolygonVertices; ++i)
    loop += std::string(i ? "," : "") + "[0,0,0]";
  loop += "]]}]}";
  expect_error([&] { uniplane::host::parse_planes_json(loop, "v.json"); },
               {"v.json: planes[0]: the number of polygon vertices is 8193", "over the limit of 8192"});
  TempDir dir("planes");
  const std::string big = dir / "planes.json";
  sized_file(big, limits::kMaxJsonFileBytes + 1);
  expect_error([&] { uniplane::host::read_planes_json(big); }, {big, "over the limit of 268435456"});
}

TEST(InputLimits, ConfigsPastTheirLimits) {
  TempDir dir("configs");
  const std::string big = dir / "config.json";
  sized_file(big, limits::kMaxJsonFileBytes + 1);
  expect_error([&] { uniplane::pipeline::PipelineConfig::load(big); },
               {big, "the size of a JSON config (bytes) is 268435457", "over the limit of 268435456"});
  expect_error([&] { uniplane::host::training::TrainConfig::load(big); },
               {big, "over the limit of 268435456"});

  const std::string fragments = dir / "fragments.json";
  write(fragments, R"({"volume_voxels": [1024, 96, 96]})");
  expect_error([&] { uniplane::host::load_fragment_config(fragments); },
               {fragments, "volume_voxels must be at most 512 per axis"});
  write(fragments, R"({"views_per_fragment": 1000})");
  expect_error([&] { uniplane::host::load_fragment_config(fragments); },
               {fragments, "views_per_fragment must be in [1, 256]"});

  const std::string data = dir / "data.json";
  write(data, R"({"val_scenes": 20000})");
  expect_error([&] { uniplane::host::training::DataSpec::load(data); },
               {data, "\"val_scenes\" is 20000, over the limit of 10000"});
  write(data, R"({"val_width": 16384, "val_height": 8192})");
  expect_error([&] { uniplane::host::training::DataSpec::load(data); },
               {data, "\"val_width x val_height\" is 134217728, over the limit of 67108864"});
}

}  // namespace
