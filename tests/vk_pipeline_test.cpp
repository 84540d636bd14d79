// Pipelines: SPIR-V reflection, lazy creation cached by (shader, specialization), specialization
// constants reaching the shader, and the on-disk VkPipelineCache keyed by the device's UUID.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/tensor.h"
#include "engine/vk/pipeline_cache.h"
#include "engine/vk/shader_registry.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

using test::TestDevice;
using test::VkTest;

class PipelineTest : public VkTest {};

TEST(ShaderRegistry, EmbedsEveryShaderAndRejectsUnknownNames) {
  const auto names = vk::shader_names();
  EXPECT_NE(std::find(names.begin(), names.end(), "basic/copy"), names.end());
  EXPECT_EQ(vk::find_shader("basic/copy")[0], 0x07230203u) << "SPIR-V magic";
  EXPECT_THROW(vk::find_shader("no/such_shader"), Error);
}

TEST(SpirvReflection, ReadsBindingsAccessPushConstantsAndSpecIds) {
  const auto iface = vk::reflect_spirv(vk::find_shader("testing/probe"), "testing/probe");
  ASSERT_EQ(iface.bindings.size(), 5u);
  EXPECT_EQ(iface.bindings[0].kind, vk::DescriptorKind::uniform_texel_buffer);
  EXPECT_FALSE(iface.bindings[0].writes);
  EXPECT_EQ(iface.bindings[1].kind, vk::DescriptorKind::storage_texel_buffer);
  EXPECT_FALSE(iface.bindings[1].reads);
  EXPECT_EQ(iface.bindings[1].image_format, 3u);  // R32f
  EXPECT_EQ(iface.bindings[2].kind, vk::DescriptorKind::storage_buffer);
  EXPECT_TRUE(iface.bindings[2].reads);
  EXPECT_FALSE(iface.bindings[2].writes);
  EXPECT_TRUE(iface.bindings[3].reads && iface.bindings[3].writes);
  EXPECT_TRUE(iface.bindings[4].writes);
  EXPECT_FALSE(iface.bindings[4].reads);
  EXPECT_EQ(iface.push_constant_bytes, 8u);
  EXPECT_EQ(iface.local_size_spec_id[0], 0);
  ASSERT_EQ(iface.spec_constants.size(), 2u);
  EXPECT_EQ(iface.spec_constants[1].id, 1u);
  EXPECT_THROW(vk::reflect_spirv(std::vector<uint32_t>{1, 2, 3, 4, 5}, "garbage"), Error);
}

TEST_F(PipelineTest, CachedBySpecializationAndSpecValuesReachTheShader) {
  vk::PipelineCache& pc = ctx().pipelines();
  const vk::Pipeline& a = pc.get("testing/probe", vk::SpecConstants().set(0, 64).set_float(1, 2.0f));
  const vk::Pipeline& b = pc.get("testing/probe", vk::SpecConstants().set(0, 64).set_float(1, 2.0f));
  const vk::Pipeline& c = pc.get("testing/probe", vk::SpecConstants().set(0, 64).set_float(1, -3.0f));
  EXPECT_EQ(&a, &b);
  EXPECT_NE(&a, &c);
  EXPECT_EQ(a.local_size[0], 64u);
  EXPECT_THROW(pc.get("testing/probe", vk::SpecConstants().set(7, 1)), Error) << "undeclared constant id";

  const uint32_t n = 37;
  std::vector<float> tex(n), in(n), acc(n, 10.0f);
  for (uint32_t i = 0; i < n; ++i) {
    tex[i] = float(i) * 0.5f;
    in[i] = 100.0f - float(i);
  }
  Tensor ttex = Tensor::from(ctx(), {n}, tex, "tex"), tin = Tensor::from(ctx(), {n}, in, "in");
  Tensor tacc = Tensor::from(ctx(), {n}, acc, "acc");
  Tensor timg = Tensor::empty(ctx(), {n}, DType::f32, "img"),
         tout = Tensor::empty(ctx(), {n}, DType::f32, "out");
  struct {
    uint32_t n;
    float bias;
  } push{n, 0.25f};
  vk::Recorder rec(ctx());
  for (const vk::Pipeline* p : {&a, &c})
    rec.dispatch(*p, {ttex, timg, tin, tacc, tout}, push, {1, 1, 1}, {"probe", std::to_string(n)});
  rec.submit_and_wait();
  const auto out = tout.download<float>(), img = timg.download<float>(), acc2 = tacc.download<float>();
  for (uint32_t i = 0; i < n; ++i) {
    EXPECT_FLOAT_EQ(out[i], tex[i] * -3.0f + in[i] + 0.25f) << i;  // the second dispatch wins
    EXPECT_EQ(img[i], float(i));
    EXPECT_EQ(acc2[i], 12.0f) << "read-modify-write twice: the hazard barrier must order them";
  }
}

TEST_F(PipelineTest, DispatchChecksArgumentsAgainstTheShader) {
  const vk::Pipeline& p = ctx().pipelines().get("testing/probe", vk::SpecConstants().set(0, 64));
  Tensor t = Tensor::empty(ctx(), {8}, DType::f32, "t");
  vk::Recorder rec(ctx());
  struct {
    uint32_t n;
    float bias;
  } push{8, 0};
  EXPECT_THROW(rec.dispatch(p, {t, t}, push, {1, 1, 1}, {"probe"}), Error) << "too few resources";
  struct {
    uint32_t n;
  } small{8};
  EXPECT_THROW(rec.dispatch(p, {t, t, t, t, t}, small, {1, 1, 1}, {"probe"}), Error)
      << "push block too small";
  Tensor unaligned = Tensor::empty(ctx(), {64}, DType::f32, "u").slice(1, 9);  // offset 4 bytes
  EXPECT_THROW(rec.dispatch(p, {t, t, unaligned, t, t}, push, {1, 1, 1}, {"probe"}), Error);
}

TEST_F(PipelineTest, PipelineCacheIsSavedPerDeviceAndReloaded) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("uniplane-pcache-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  vk::ContextOptions o;
  o.pipeline_cache_dir = dir.string();
  std::string file;
  {
    auto engine = TestDevice::get().make_context(o);
    EXPECT_FALSE(engine->pipelines().loaded_from_disk());
    engine->pipelines().get("basic/copy", vk::SpecConstants().set(0, 256));
    file = engine->pipelines().cache_file();
  }
  ASSERT_TRUE(fs::exists(file));
  EXPECT_NE(file.find("pipelines-"), std::string::npos);
  {
    auto engine = TestDevice::get().make_context(o);
    EXPECT_TRUE(engine->pipelines().loaded_from_disk());
  }
  // A corrupt file is ignored, not fatal.
  {
    std::ofstream(file, std::ios::binary | std::ios::trunc)
        << "garbage that is not a pipeline cache at all!!";
  }
  {
    auto engine = TestDevice::get().make_context(o);
    EXPECT_FALSE(engine->pipelines().loaded_from_disk());
    EXPECT_NO_THROW(engine->pipelines().get("basic/copy", vk::SpecConstants().set(0, 256)));
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace uniplane
