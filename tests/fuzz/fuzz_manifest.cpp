// Manifests (host/util/manifest_lines.h): the batch manifest ("NAME SCENE_DIR [GT_DIR]", folders a/ and b/
// exist beside it) and eval's ("[NAME] PRED GT"), read from a file; short inputs also as a --shard value
// (those without a NUL byte, as a command-line argument cannot hold one).
#include "host/batch/batch_manifest.h"
#include "host/eval/scene_list.h"
#include "tests/fuzz/fuzz_support.h"

using uniplane::fuzz::refused_or_ok;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  const fs::path dir = uniplane::fuzz::scratch_dir() / "manifest";
  fs::create_directories(dir / "a");
  fs::create_directories(dir / "b");
  const std::string path = (dir / "scenes.txt").string();
  const std::string_view text = uniplane::fuzz::as_text(data, size);
  uniplane::fuzz::write_file(path, text);
  refused_or_ok(path, [&] { uniplane::host::read_batch_manifest(path); });
  refused_or_ok(path, [&] { uniplane::host::scenes_from_manifest(path); });
  // A --shard value comes from the command line, so it never holds a NUL byte.
  if (size <= 32 && text.find('\0') == std::string_view::npos) {
    const std::string shard(text);
    refused_or_ok(shard, [&] {
      const auto s = uniplane::host::parse_shard(shard);
      uniplane::host::shard_scenes(100, s);
    });
  }
  return 0;
}
