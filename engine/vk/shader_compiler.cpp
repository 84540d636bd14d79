#include "engine/vk/shader_compiler.h"

#include <glslang/Public/ResourceLimits.h>
#include <glslang/Public/ShaderLang.h>
#include <glslang/SPIRV/GlslangToSpv.h>

#include <filesystem>
#include <fstream>
#include <list>
#include <mutex>
#include <sstream>

#include "engine/util/error.h"

namespace uniplane::vk {

namespace {

namespace fs = std::filesystem;

bool read_text(const fs::path& p, std::string& out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream s;
  s << in.rdbuf();
  out = s.str();
  return bool(in) || in.eof();
}

// "#include" as glslangValidator resolves it: the including file's folder first, then the include
// folders. The includer owns the text of every header until the shader is compiled.
class FolderIncluder : public glslang::TShader::Includer {
 public:
  explicit FolderIncluder(std::vector<std::string> dirs) : dirs_(std::move(dirs)) {}

  IncludeResult* includeLocal(const char* header, const char* includer, size_t) override {
    std::vector<fs::path> candidates{fs::path(includer).parent_path() / header};
    for (const std::string& d : dirs_) candidates.push_back(fs::path(d) / header);
    for (const fs::path& c : candidates) {
      std::string text;
      if (!fs::is_regular_file(c) || !read_text(c, text)) continue;
      texts_.push_back(std::move(text));
      const std::string& t = texts_.back();
      return new IncludeResult(c.string(), t.data(), t.size(), nullptr);  // freed in releaseInclude
    }
    std::string message = "cannot find \"";
    message.append(header).append("\" (searched");
    for (const fs::path& c : candidates) message.append(" ").append(c.string());
    texts_.push_back(message.append(")"));
    const std::string& t = texts_.back();
    return new IncludeResult("", t.data(), t.size(), nullptr);
  }
  IncludeResult* includeSystem(const char* header, const char* includer, size_t depth) override {
    return includeLocal(header, includer, depth);
  }
  void releaseInclude(IncludeResult* r) override { delete r; }

 private:
  std::vector<std::string> dirs_;
  std::list<std::string> texts_;  // stable addresses
};

void initialize_glslang() {
  static std::once_flag once;  // glslang's process-wide tables, built once and never torn down
  std::call_once(once, [] { glslang::InitializeProcess(); });
}

}  // namespace

std::vector<uint32_t> compile_glsl_compute(const std::string& path, const GlslCompileOptions& options) {
  std::string source;
  if (!fs::is_regular_file(path) || !read_text(path, source))
    throw Error(path + ": cannot read the shader source");
  initialize_glslang();
  glslang::TShader shader(EShLangCompute);
  const char* text = source.c_str();
  const int length = int(source.size());
  const char* name = path.c_str();
  shader.setStringsWithLengthsAndNames(&text, &length, &name, 1);
  shader.setEnvInput(glslang::EShSourceGlsl, EShLangCompute, glslang::EShClientVulkan, 100);
  shader.setEnvClient(glslang::EShClientVulkan, glslang::EShTargetVulkan_1_2);
  shader.setEnvTarget(glslang::EShTargetSpv, glslang::EShTargetSpv_1_5);
  const auto messages = EShMessages(EShMsgSpvRules | EShMsgVulkanRules);
  FolderIncluder includer(options.include_dirs);
  if (!shader.parse(GetDefaultResources(), 100, false, messages, includer))
    throw Error(path + ": the shader does not compile:\n" + shader.getInfoLog());
  glslang::TProgram program;
  program.addShader(&shader);
  if (!program.link(messages)) throw Error(path + ": the shader does not link:\n" + program.getInfoLog());
  std::vector<uint32_t> spirv;
  spv::SpvBuildLogger logger;
  glslang::SpvOptions spv_options;
  glslang::GlslangToSpv(*program.getIntermediate(EShLangCompute), spirv, &logger, &spv_options);
  if (const std::string log = logger.getAllMessages(); log.find("error") != std::string::npos)
    throw Error(path + ": SPIR-V generation failed:\n" + log);
  return spirv;
}

}  // namespace uniplane::vk
