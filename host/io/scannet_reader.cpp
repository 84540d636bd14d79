// ScanNet exports. Python exporter (NeuralRecon): color/<i>.jpg, depth/<i>.png, pose/<i>.txt. C++
// SensReader naming (what PlanarRecon's loader reads): color/frame-%06d.color.jpg,
// depth/frame-%06d.depth.pgm, pose/frame-%06d.pose.txt. Both: intrinsic/intrinsic_color.txt (4x4; its
// upper-left 3x3 is K) and optionally intrinsic/intrinsic_depth.txt. Depth is uint16 millimetres.
// Frames ScanNet could not track have -inf poses: they are skipped with one warning.
#include "engine/util/error.h"
#include "host/io/camera_files.h"
#include "host/io/frame_files.h"
#include "host/io/layout_readers.h"

namespace uniplane::host {

namespace fs = std::filesystem;

LayoutRead read_scannet_folder(const fs::path& dir, SceneLayout layout, const SceneReadOptions& options) {
  const bool sens = layout == SceneLayout::scannet_sens;
  const std::string prefix = sens ? "frame-" : "";
  const NumberedFiles color =
      sens ? find_numbered_files(dir / "color", prefix, {".color.jpg", ".color.png"}, true)
           : find_numbered_files(dir / "color", prefix, {".jpg", ".png"}, false);
  const NumberedFiles depth =
      sens ? find_numbered_files(dir / "depth", prefix, {".depth.pgm", ".depth.png"}, true)
           : find_numbered_files(dir / "depth", prefix, {".png", ".pgm"}, false);
  const NumberedFiles pose = find_numbered_files(dir / "pose", prefix, {sens ? ".pose.txt" : ".txt"}, sens);
  if (color.files.empty() && pose.files.empty())
    throw Error(dir.string() + ": no ScanNet frames: expected " + color.expected_path(0) + " and " +
                pose.expected_path(0) + " (" + layout_name(layout) + " layout)");

  LayoutRead out;
  out.scene.layout = layout;
  out.world_z_up = true;
  FrameAssembly how;
  how.fps = options.fps;
  how.skip_non_finite_poses = true;
  if (auto K = intrinsics_override(options, &out.k_source)) {
    how.K = how.K_depth = *K;
  } else {
    const fs::path color_k = dir / "intrinsic" / "intrinsic_color.txt";
    std::error_code ec;
    if (!fs::is_regular_file(color_k, ec))
      throw Error(color_k.string() + ": ScanNet colour intrinsics are missing (or give them explicitly)");
    how.K = read_intrinsics_file(color_k.string());
    out.k_source = color_k.string();
    const fs::path depth_k = dir / "intrinsic" / "intrinsic_depth.txt";
    if (fs::is_regular_file(depth_k, ec)) {
      how.K_depth = read_intrinsics_file(depth_k.string());
    } else {
      how.K_depth = how.K;
      out.depth_k_from_color = true;
    }
  }
  const auto files = pair_frame_files(color, depth, pose,
                                      [sens](long n) { return sens ? six_digits(n) : std::to_string(n); });
  assemble_frames(files, how, out.scene);
  return out;
}

}  // namespace uniplane::host
