// 7-Scenes / tsdf-fusion layout: frame-%06d.color.(png|jpg), frame-%06d.depth.png (uint16 mm, 65535 =
// invalid), frame-%06d.pose.txt (camera-to-world) and camera-intrinsics.txt (3x3) in one folder. Its
// world is not gravity-aligned; tsdf-fusion-python ships gravity-direction.txt beside the frames.
#include "engine/util/error.h"
#include "host/io/camera_files.h"
#include "host/io/frame_files.h"
#include "host/io/layout_readers.h"

namespace uniplane::host {

namespace fs = std::filesystem;

LayoutRead read_seven_scenes_folder(const fs::path& dir, const SceneReadOptions& options) {
  const NumberedFiles color = find_numbered_files(dir, "frame-", {".color.png", ".color.jpg"}, true);
  const NumberedFiles depth = find_numbered_files(dir, "frame-", {".depth.png", ".depth.pgm"}, true);
  const NumberedFiles pose = find_numbered_files(dir, "frame-", {".pose.txt"}, true);
  if (color.files.empty() && pose.files.empty())
    throw Error(dir.string() + ": no 7-Scenes frames: expected " + color.expected_path(0) + " and " +
                pose.expected_path(0));

  LayoutRead out;
  out.scene.layout = SceneLayout::seven_scenes;
  FrameAssembly how;
  how.fps = options.fps;
  if (auto K = intrinsics_override(options, &out.k_source)) {
    how.K = *K;
  } else {
    const fs::path k_file = dir / "camera-intrinsics.txt";
    std::error_code ec;
    if (fs::is_regular_file(k_file, ec)) {
      how.K = read_intrinsics_file(k_file.string());
      out.k_source = k_file.string();
    } else {
      // The 7-Scenes release states fx = fy = 585, (cx, cy) = (320, 240) for its 640x480 Kinect frames.
      how.K << 585, 0, 320, 0, 585, 240, 0, 0, 1;
      out.k_source = "the 7-Scenes default K (no camera-intrinsics.txt)";
      out.scene.warnings.push_back(k_file.string() +
                                   " is missing: using the 7-Scenes Kinect K (fx = fy = 585, cx = 320, "
                                   "cy = 240)");
    }
  }
  how.K_depth = how.K;  // one K is shipped; the (unregistered) colour and depth cameras share it
  const auto files = pair_frame_files(color, depth, pose, [](long n) { return six_digits(n); });
  assemble_frames(files, how, out.scene);
  return out;
}

}  // namespace uniplane::host
