// Pose files (host/io/camera_files.h: ScanNet, 7-Scenes, synth): 16 numbers, then the rigid-pose checks.
#include "host/io/camera_files.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string source = "fuzz-input-pose.txt";
  try {
    const auto pose = uniplane::host::parse_pose_text(uniplane::fuzz::as_text(data, size), source);
    if (pose.finite) uniplane::host::check_rigid_pose(pose.matrix, source);
  } catch (const uniplane::Error& e) {
    uniplane::fuzz::require_names(e, source);
  }
  return 0;
}
