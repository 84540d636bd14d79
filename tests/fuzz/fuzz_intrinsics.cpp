// Intrinsics files (host/io/camera_files.h): 9, 16 or 4 numbers, the K checks, and the image-size check
// and scaling every reader applies next.
#include "host/io/camera_files.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string source = "fuzz-input-intrinsics.txt";
  try {
    const Eigen::Matrix3d K =
        uniplane::host::parse_intrinsics_text(uniplane::fuzz::as_text(data, size), source);
    uniplane::host::check_image_matches_intrinsics(K, 640, 480, source, source);
    uniplane::host::scale_intrinsics(K, 640, 480, 320, 240);
  } catch (const uniplane::Error& e) {
    uniplane::fuzz::require_names(e, source);
  }
  return 0;
}
