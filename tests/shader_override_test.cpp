// ContextOptions::shader_dir: edited GLSL compiled at run time in place of the embedded SPIR-V. An
// unedited copy compiles to the embedded words exactly (the run-time compile matches the build's); an
// edited copy is picked up (copy writes x + 1, its SPIR-V hash differs); a syntax error names the
// file and line; a changed binding or push-constant block is an interface error naming the line; a file
// that names no embedded shader is refused when the context is made.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/ops/basic.h"
#include "engine/tensor.h"
#include "engine/util/error.h"
#include "engine/vk/pipeline_cache.h"
#include "engine/vk/shader_override.h"
#include "engine/vk/shader_registry.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_device.h"

namespace uniplane {
namespace {

namespace fs = std::filesystem;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// shaders/basic/copy.comp from the source tree, with `from` replaced by `to` (the text must contain it).
std::string edited_copy(const std::string& from, const std::string& to) {
  std::string text = read_text(fs::path(__FILE__).parent_path().parent_path() / "shaders/basic/copy.comp");
  if (from.empty()) return text;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// A shader dir holding just basic/copy.comp with `text`.
std::unique_ptr<test::TempDir> copy_dir(const std::string& name, const std::string& text) {
  auto dir = std::make_unique<test::TempDir>(name);
  fs::create_directories(dir->str("basic"));
  std::ofstream(dir->str("basic/copy.comp")) << text;
  return dir;
}

// The line of `text` (1-based) holding `needle`.
int line_of(const std::string& text, const std::string& needle) {
  std::istringstream in(text);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
    if (line.find(needle) != std::string::npos) return n;
  return -1;
}

class ShaderOverride : public test::VkTest {
 protected:
  std::unique_ptr<vk::Context> context_for(const std::string& dir) {
    vk::ContextOptions o;
    o.shader_dir = dir;
    return test::TestDevice::get().make_context(o);
  }
  // copy of 7 words of 5 on `c`.
  static std::vector<uint32_t> copy_five(vk::Context& c) {
    const Tensor x = Tensor::from(c, {7}, std::vector<uint32_t>(7, 5u), "x");
    Tensor y = Tensor::empty(c, {7}, DType::u32, "y");
    vk::Recorder rec(c);
    ops::copy(rec, x, y);
    rec.submit_and_wait();
    return y.download<uint32_t>();
  }
};

TEST_F(ShaderOverride, AnUneditedCopyCompilesToTheEmbeddedWords) {
  const auto dir = copy_dir("shader-copy", edited_copy("", ""));
  const auto c = context_for(dir->str());
  for (uint32_t v : copy_five(*c)) EXPECT_EQ(v, 5u);
  const auto o = c->pipelines().shader_overrides();
  ASSERT_EQ(o.size(), 1u);
  EXPECT_EQ(o[0].name, "basic/copy");
  EXPECT_EQ(o[0].path, dir->str("basic/copy.comp"));
  EXPECT_TRUE(o[0].same_as_embedded);
  EXPECT_EQ(o[0].spirv_hash, vk::spirv_hash(vk::find_shader("basic/copy")));
}

TEST_F(ShaderOverride, AnEditedShaderIsPickedUp) {
  const auto dir =
      copy_dir("shader-edit", edited_copy("= x[p.src_offset + i];", "= x[p.src_offset + i] + 1u;"));
  const auto c = context_for(dir->str());
  for (uint32_t v : copy_five(*c)) EXPECT_EQ(v, 6u);
  const auto o = c->pipelines().shader_overrides();
  ASSERT_EQ(o.size(), 1u);
  EXPECT_FALSE(o[0].same_as_embedded);
  EXPECT_NE(o[0].spirv_hash, vk::spirv_hash(vk::find_shader("basic/copy")));
  for (uint32_t v : copy_five(ctx())) EXPECT_EQ(v, 5u);  // the default context keeps the embedded shader
}

TEST_F(ShaderOverride, ASyntaxErrorNamesFileAndLine) {
  const std::string text = edited_copy("= x[p.src_offset + i];", "= x[p.src_offset + i] +;");
  const auto dir = copy_dir("shader-syntax", text);
  const auto c = context_for(dir->str());
  try {
    copy_five(*c);
    FAIL() << "the broken shader compiled";
  } catch (const Error& e) {
    const std::string where =
        dir->str("basic/copy.comp") + ":" + std::to_string(line_of(text, "x[p.src_offset + i] +;"));
    EXPECT_NE(std::string(e.what()).find(where), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("does not compile"), std::string::npos) << e.what();
  }
}

TEST_F(ShaderOverride, AChangedBindingIsAnInterfaceError) {
  const std::string text = edited_copy("binding = 0", "binding = 2");
  const auto dir = copy_dir("shader-binding", text);
  const auto c = context_for(dir->str());
  try {
    copy_five(*c);
    FAIL() << "the changed interface was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("interface differs"), std::string::npos) << m;
    EXPECT_NE(m.find("binding 0"), std::string::npos) << m;  // missing
    const std::string where =
        dir->str("basic/copy.comp") + ":" + std::to_string(line_of(text, "binding = 2"));
    EXPECT_NE(m.find(where + ": binding 2"), std::string::npos) << m;  // not in the embedded shader
  }
}

TEST_F(ShaderOverride, AChangedPushBlockIsAnInterfaceError) {
  const std::string text = edited_copy("uint n; uint src_offset; uint dst_offset;",
                                       "uint n; uint src_offset; uint dst_offset; uint extra;");
  const auto dir = copy_dir("shader-push", text);
  const auto c = context_for(dir->str());
  try {
    copy_five(*c);
    FAIL() << "the changed push constants were accepted";
  } catch (const Error& e) {
    const std::string where =
        dir->str("basic/copy.comp") + ":" + std::to_string(line_of(text, "push_constant"));
    EXPECT_NE(
        std::string(e.what()).find(where + ": the push constants are 16 bytes; the embedded shader's are 12"),
        std::string::npos)
        << e.what();
  }
}

TEST_F(ShaderOverride, AFileNamingNoShaderIsRefused) {
  test::TempDir dir("shader-unknown");
  fs::create_directories(dir.str("basic"));
  std::ofstream(dir.str("basic/fil.comp")) << "#version 450\nvoid main() {}\n";
  try {
    context_for(dir.str());
    FAIL() << "a misspelt shader file was accepted";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(dir.str("basic/fil.comp")), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("no embedded shader named 'basic/fil'"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(context_for(dir.str("missing")), Error);
}

// The run-time compile uses the build's flags: shaders with includes from common/ and from their own
// folder, specialisation constants and subgroup operations compile to the embedded words (the source
// tree's shaders/ as the shader dir; no device needed).
TEST(ShaderCompile, TheSourceTreeCompilesToTheEmbeddedWords) {
  const std::string root = (fs::path(__FILE__).parent_path().parent_path() / "shaders").string();
  for (const char* name : {"basic/copy", "conv2d/depthwise", "gemm/rotate", "sparse_conv/gather_rotate_vec4",
                           "attention/forward_chunk"}) {
    const auto embedded = vk::find_shader(name);
    const auto o = vk::load_shader_override(root, name, embedded, vk::reflect_spirv(embedded, name));
    ASSERT_TRUE(o.has_value()) << name;
    EXPECT_TRUE(o->same_as_embedded) << name;
  }
}

}  // namespace
}  // namespace uniplane
