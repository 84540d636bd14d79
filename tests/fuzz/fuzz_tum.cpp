// TUM RGB-D text files (host/io/tum_reader.cpp): the input is rgb.txt, depth.txt and groundtruth.txt
// one after another, separated by lines "%%" (fewer parts: the later files are absent), written into a
// scratch folder and read by the TUM layout reader (lists, quaternion poses, nearest-in-time association).
#include "host/io/layout_readers.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  namespace fs = std::filesystem;
  const fs::path dir = uniplane::fuzz::scratch_dir() / "tum";
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir);
  const char* names[3] = {"rgb.txt", "depth.txt", "groundtruth.txt"};
  std::string_view rest = uniplane::fuzz::as_text(data, size);
  for (int part = 0; part < 3; ++part) {
    const size_t cut = part < 2 ? rest.find("\n%%\n") : std::string_view::npos;
    uniplane::fuzz::write_file(dir / names[part], rest.substr(0, cut));
    if (cut == std::string_view::npos) break;
    rest = rest.substr(cut + 4);
  }
  uniplane::host::SceneReadOptions options;
  options.tum_camera = "default";
  try {
    uniplane::host::read_tum_folder(dir, options);
  } catch (const uniplane::Error& e) {
    uniplane::fuzz::require_names(e, dir.string());
  }
  return 0;
}
