// Colour and depth images (host/io/image_files.h): PNG, JPEG or anything OpenCV decodes, written as a
// file and read as the scene readers read frames: 8-bit RGB colour, and 16-bit / float depth in metres.
#include "host/io/image_files.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = (uniplane::fuzz::scratch_dir() / "frame").string();
  uniplane::fuzz::write_file(path, uniplane::fuzz::as_text(data, size));
  try {
    uniplane::host::read_color_image(path);
  } catch (const uniplane::Error& e) {
    uniplane::fuzz::require_names(e, path);
  }
  try {
    uniplane::host::DepthEncoding encoding;
    encoding.metres_per_unit = 1.0 / 5000.0;
    uniplane::host::read_depth_image(path, encoding, 0, 0, 10.0);
  } catch (const uniplane::Error& e) {
    uniplane::fuzz::require_names(e, path);
  }
  return 0;
}
