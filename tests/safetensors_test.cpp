// safetensors I/O (engine/nn/safetensors) against bytes spelled out here, the rules a reader must
// enforce on corrupt input, and checkpoints (engine/nn/checkpoint) of parameters + AdamW state.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>

#include "engine/nn/checkpoint.h"
#include "engine/nn/module.h"
#include "engine/nn/safetensors.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;

// Two tensors, a = F32 [1, -2] and b = I32 [7], and metadata {"step": "12"}: the 8-byte length 144
// (0x90), the JSON header (keys sorted, 137 bytes, then 7 spaces to reach a multiple of 8), the data.
std::string spelled_out() {
  const std::string json =
      R"({"__metadata__":{"step":"12"},"a":{"data_offsets":[0,8],"dtype":"F32","shape":[2]},)"
      R"("b":{"data_offsets":[8,12],"dtype":"I32","shape":[1]}})";
  std::string bytes("\x90\x00\x00\x00\x00\x00\x00\x00", 8);
  bytes += json + "       ";
  bytes += std::string(
      "\x00\x00\x80\x3f"   // 1.0f
      "\x00\x00\x00\xc0"   // -2.0f
      "\x07\x00\x00\x00",  // 7
      12);
  return bytes;
}

nn::SafeTensorsFile small_file() {
  nn::SafeTensorsFile f;
  const float a[2] = {1.0f, -2.0f};
  const int32_t b[1] = {7};
  f.add("a", DType::f32, {2}, a);
  f.add("b", DType::i32, {1}, b);
  f.metadata["step"] = "12";
  return f;
}

std::string header_of(const std::string& json) {
  std::string out(8, '\0');
  const uint64_t n = json.size();
  std::memcpy(out.data(), &n, 8);
  return out + json;
}

// Expects decode to throw an Error whose message names the source and contains `rule`.
void expect_rejected(const std::string& bytes, const std::string& rule) {
  try {
    nn::decode_safetensors(bytes, "bad.safetensors");
    ADD_FAILURE() << "accepted; expected: " << rule;
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("bad.safetensors"), std::string::npos) << m;
    EXPECT_NE(m.find(rule), std::string::npos) << m;
  }
}

TEST(Safetensors, EncodesTheSpelledOutBytes) {
  const std::string got = nn::encode_safetensors(small_file());
  EXPECT_EQ(got, spelled_out());
}

TEST(Safetensors, DecodesTheSpelledOutBytesAndForeignLayouts) {
  const nn::SafeTensorsFile f = nn::decode_safetensors(spelled_out(), "mem");
  ASSERT_EQ(f.tensors.size(), 2u);
  EXPECT_EQ(f.find("a")->values<float>(), (std::vector<float>{1.0f, -2.0f}));
  EXPECT_EQ(f.find("b")->values<int32_t>(), (std::vector<int32_t>{7}));
  EXPECT_EQ(f.find("a")->shape, (Shape{2}));
  EXPECT_EQ(f.metadata.at("step"), "12");
  EXPECT_THROW(f.find("a")->values<int32_t>(), Error);  // dtype mismatch
  // Another writer's layout: other key order, whitespace, no padding, b's data first, a scalar.
  const std::string json =
      R"({ "a": {"dtype": "F32", "shape": [1, 2], "data_offsets": [4, 12]}, "s": {"dtype": "U32", "shape": [],)"
      R"( "data_offsets": [12, 16]}, "b": {"dtype": "I32", "shape": [1], "data_offsets": [0, 4]} })";
  std::string bytes = header_of(json);
  bytes += std::string("\x07\x00\x00\x00\x00\x00\x80\x3f\x00\x00\x00\xc0\x2a\x00\x00\x00", 16);
  const nn::SafeTensorsFile g = nn::decode_safetensors(bytes, "mem");
  EXPECT_EQ(g.find("a")->values<float>(), (std::vector<float>{1.0f, -2.0f}));
  EXPECT_EQ(g.find("a")->shape, (Shape{1, 2}));
  EXPECT_EQ(g.find("b")->values<int32_t>(), (std::vector<int32_t>{7}));
  EXPECT_EQ(g.find("s")->values<uint32_t>(), (std::vector<uint32_t>{42}));
  EXPECT_TRUE(g.metadata.empty());
}

TEST(Safetensors, RejectsCorruptInput) {
  const std::string good = spelled_out();
  expect_rejected(good.substr(0, 5), "shorter than the 8-byte header length");
  expect_rejected(good.substr(0, 100), "truncated: the header needs 144 bytes");
  expect_rejected(good.substr(0, good.size() - 2), "are outside the 10 data bytes");
  expect_rejected(good + "xyz", "the tensors cover 12 data bytes, but the file has 15");
  expect_rejected(header_of(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]})") + "abcd",
                  "not valid JSON");
  expect_rejected(header_of("[1, 2]"), "does not start with '{'");
  std::string huge(8, '\xff');
  expect_rejected(huge, "the header length is 18446744073709551615, over the limit of 104857600");
  expect_rejected(header_of(R"({"a": {"dtype": "F32", "shape": [2], "data_offsets": [0, 8]}})") + "abcd",
                  "outside the 4 data bytes");
  expect_rejected(header_of(R"({"a": {"dtype": "F32", "shape": [3], "data_offsets": [0, 8]}})") + "abcdefgh",
                  "needs 12");
  expect_rejected(header_of(R"({"a": {"dtype": "F8_E4M3", "shape": [1], "data_offsets": [0, 1]}})") + "a",
                  "dtype \"F8_E4M3\" is not one of F64, F32, F16, BF16, I64");
  expect_rejected(header_of(R"({"a": {"dtype": "I64", "shape": [2], "data_offsets": [0, 8]}})") + "abcdefgh",
                  "needs 16");
  expect_rejected(header_of(R"({"a": {"dtype": "F32", "shape": [1], "data_offsets": [0, 4]},)"
                            R"( "b": {"dtype": "F32", "shape": [1], "data_offsets": [2, 6]}})") +
                      "abcdef",
                  "gaps and overlaps are not allowed");
  expect_rejected(header_of(R"({"a": {"dtype": "F32", "shape": [-1], "data_offsets": [0, 4]}})") + "abcd",
                  "not a non-negative integer");
  expect_rejected(header_of(R"({"a": {"dtype": "F32", "shape": [1]}})") + "abcd", "missing \"data_offsets\"");
  expect_rejected(header_of(R"({"__metadata__": {"step": 3}})"), "is not a string");
}

TEST(Safetensors, SavesAtomicallyAndLoadsFiles) {
  const fs::path dir = fs::temp_directory_path() / ("uniplane_st_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const std::string path = (dir / "sub" / "t.safetensors").string();
  nn::save_safetensors(path, small_file());
  std::ifstream in(path, std::ios::binary);
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bytes, spelled_out());
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "sub"), fs::directory_iterator()), 1);  // no temp left
  EXPECT_EQ(nn::load_safetensors(path).metadata.at("step"), "12");
  try {
    nn::load_safetensors((dir / "missing.safetensors").string());
    ADD_FAILURE() << "loaded a missing file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.safetensors: cannot open"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

class Net : public nn::Module {
 public:
  Net() {
    add_parameter("w", {3, 5}, nn::Init::uniform(-1, 1));
    add_parameter("b", {5}, nn::Init::uniform(-1, 1), false);
  }
};

class Checkpoint : public test::VkTest {};

TEST_F(Checkpoint, RoundTripsParametersStateAndStep) {
  const fs::path dir = fs::temp_directory_path() / ("uniplane_ck_" + std::to_string(::getpid()));
  const std::string path = (dir / "c.safetensors").string();
  Net a;
  nn::ParameterArena& arena_a = a.materialize(ctx(), 1);
  nn::AdamW opt_a(arena_a);
  {
    for (nn::Parameter* p : arena_a.parameters()) {
      std::vector<float> g(size_t(p->numel()));
      for (size_t i = 0; i < g.size(); ++i) g[i] = float(i % 7) * 0.1f;
      Tensor grad = p->grad;
      grad.upload(g);
    }
    vk::Recorder rec(ctx());
    opt_a.step(rec, 0.01);
    opt_a.step(rec, 0.01);
    rec.submit_and_wait();
  }
  nn::save_checkpoint(path, arena_a, &opt_a, {42, {{"lr", 0.01}}});
  const nn::SafeTensorsFile f = nn::load_safetensors(path);
  EXPECT_NE(f.find("optimizer.exp_avg_sq.b"), nullptr);
  EXPECT_EQ(f.metadata.at("optimizer"), "adamw");

  Net b;
  nn::ParameterArena& arena_b = b.materialize(ctx(), 2);  // another init
  nn::AdamW opt_b(arena_b);
  const nn::CheckpointInfo info = nn::load_checkpoint(path, arena_b, &opt_b);
  EXPECT_EQ(info.step, 42);
  EXPECT_EQ(info.config["lr"], 0.01);
  EXPECT_EQ(opt_b.step_count(), 2);
  EXPECT_EQ(arena_b.values().download<float>(), arena_a.values().download<float>());
  for (size_t i = 0; i < opt_a.state().size(); ++i)
    EXPECT_EQ(opt_b.state()[i].second.download<float>(), opt_a.state()[i].second.download<float>());

  // A model whose parameter has another shape, or a file whose tensor has another dtype, is refused.
  class Other : public nn::Module {
   public:
    Other() {
      add_parameter("w", {5, 3}, nn::Init::zeros());
      add_parameter("b", {5}, nn::Init::zeros());
    }
  } other;
  nn::ParameterArena& arena_o = other.materialize(ctx(), 3);
  try {
    nn::load_checkpoint(path, arena_o, nullptr);
    ADD_FAILURE() << "loaded into a model of another shape";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'w' has shape 3x5, the model expects 5x3"), std::string::npos)
        << e.what();
  }
  EXPECT_EQ(arena_o.values().download<float>(), std::vector<float>(size_t(arena_o.padded_numel()), 0.0f));
  nn::SafeTensorsFile g = f;
  for (nn::SafeTensor& t : g.tensors)
    if (t.name == "b") t.dtype = nn::StoredType::i32;
  nn::save_safetensors(path, g);
  try {
    nn::load_checkpoint(path, arena_b, &opt_b);
    ADD_FAILURE() << "loaded an I32 parameter";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("tensor 'b' (I32 5): expected a floating-point dtype"),
              std::string::npos)
        << e.what();
  }
  // The optimizer kind must match.
  nn::save_checkpoint(path, arena_a, &opt_a, {42, {}});
  nn::Sgd sgd(arena_b);
  try {
    nn::load_checkpoint(path, arena_b, &sgd);
    ADD_FAILURE() << "loaded AdamW state into SGD";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("checkpoint optimizer is 'adamw', this run uses 'sgd'"),
              std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

// A PyTorch-style export: a weight in F16, a running statistic in F64, the counter in I64 (torch's
// num_batches_tracked). The checkpoint loads them converted; an inexact counter or an integer parameter is
// refused, naming the file, the tensor and the rule, and nothing is uploaded.
TEST_F(Checkpoint, LoadsForeignDtypesConverted) {
  class Norm : public nn::Module {
   public:
    Norm() {
      add_parameter("w", {3}, nn::Init::zeros());
      add_buffer("running_var", {2}, 1.0f);
      add_buffer("num_batches_tracked", {}, 0.0f);
    }
  } norm;
  nn::ParameterArena& arena = norm.materialize(ctx(), 1);
  const fs::path dir = fs::temp_directory_path() / ("uniplane_ckf_" + std::to_string(::getpid()));
  const std::string path = (dir / "c.safetensors").string();
  nn::save_checkpoint(path, arena, nullptr, {7, {}});
  const nn::SafeTensorsFile saved = nn::load_safetensors(path);
  auto with = [&](const std::string& name, nn::StoredType dtype, const std::string& bytes) {
    nn::SafeTensorsFile f = saved;
    for (nn::SafeTensor& t : f.tensors)
      if (t.name == name) {
        t.dtype = dtype;
        t.data.assign(bytes.begin(), bytes.end());
      }
    nn::save_safetensors(path, f);
  };
  with("w", nn::StoredType::f16, std::string("\x00\x3c\x00\xc0\x01\x00", 6));  // 1, -2, 2^-24
  nn::SafeTensorsFile f = nn::load_safetensors(path);
  for (nn::SafeTensor& t : f.tensors) {
    if (t.name == "running_var") {
      t.dtype = nn::StoredType::f64;  // 0.5, 0.1 (rounds to 0.1f)
      const std::string b("\x00\x00\x00\x00\x00\x00\xe0\x3f\x9a\x99\x99\x99\x99\x99\xb9\x3f", 16);
      t.data.assign(b.begin(), b.end());
    }
    if (t.name == "num_batches_tracked") {
      t.dtype = nn::StoredType::i64;  // 1234
      const std::string b("\xd2\x04\x00\x00\x00\x00\x00\x00", 8);
      t.data.assign(b.begin(), b.end());
    }
  }
  nn::save_safetensors(path, f);
  EXPECT_EQ(nn::load_checkpoint(path, arena, nullptr).step, 7);
  EXPECT_EQ(arena.at("w").value.download<float>(), (std::vector<float>{1.0f, -2.0f, std::ldexp(1.0f, -24)}));
  EXPECT_EQ(arena.buffer("running_var").value.download<float>(), (std::vector<float>{0.5f, 0.1f}));
  EXPECT_EQ(arena.buffer("num_batches_tracked").value.download<float>(), std::vector<float>{1234.0f});

  auto expect_refused = [&](const std::string& rule) {
    const std::vector<float> values = arena.values().download<float>(),
                             buffers = arena.buffer_values().download<float>();
    try {
      nn::load_checkpoint(path, arena, nullptr);
      ADD_FAILURE() << "accepted; expected: " << rule;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(path + ": tensor " + rule), std::string::npos) << e.what();
    }
    EXPECT_EQ(arena.values().download<float>(), values);
    EXPECT_EQ(arena.buffer_values().download<float>(), buffers);
  };
  with("num_batches_tracked", nn::StoredType::i64, std::string("\x01\x00\x00\x01\x00\x00\x00\x00", 8));
  expect_refused(
      "'num_batches_tracked' (I64 scalar): I64 value 16777217 at element 0 is not exactly "
      "representable in F32");
  with("w", nn::StoredType::i32, std::string("\x01\x00\x00\x00\x02\x00\x00\x00\x03\x00\x00\x00", 12));
  expect_refused("'w' (I32 3): expected a floating-point dtype");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uniplane
