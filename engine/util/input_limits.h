// The limits on everything a user's file can make the readers and the host loops count, in one place:
// every reader of outside input checks its input against these before it loops or allocates, and throws
// Error naming the file, the rule and the limit past them (input_limit_error). Each value is far above any
// real input of its kind (the reason is given beside it) and low enough that what it admits fits in a
// node's memory, so that a corrupt or hostile file ends with a clear message instead of an out-of-memory
// kill, an hour-long loop or an integer overflow. The README's "Input limits" table lists where each is
// checked.
#pragma once

#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>

#include "engine/util/error.h"

namespace uniplane::limits {

// Text files read whole (poses, intrinsics, TUM lists, manifests): the largest real one, a TUM
// groundtruth.txt of a long sequence, is a few MB.
inline constexpr uint64_t kMaxTextFileBytes = 64ull << 20;
// JSON files (planes.json, configs, run records): a planes.json of a large building with dense polygons
// stays below 100 MB; configs are a few KB.
inline constexpr uint64_t kMaxJsonFileBytes = 256ull << 20;
// Manifest lines with a scene (batch and eval): a whole dataset is thousands of scenes.
inline constexpr uint64_t kMaxManifestEntries = 1ull << 20;

// Frames of one scene (numbered files, TUM list entries): ScanNet's longest scans have ~10^4 frames; a
// million is nine hours of 30 fps video.
inline constexpr uint64_t kMaxFramesPerScene = 1'000'000;
// Validation scenes of a training run (the data spec): each is synthesised, reconstructed and scored at
// every validation; runs here use 5.
inline constexpr uint64_t kMaxValidationScenes = 10'000;
// Decoded images (colour and depth): 16384 per side and 64 megapixels (8K video is 33 MP). OpenCV's own
// cap (CV_IO_MAX_IMAGE_PIXELS, 2^30) bounds the decode itself.
inline constexpr int kMaxImageSide = 16384;
inline constexpr uint64_t kMaxImagePixels = 1ull << 26;

// PLY meshes, read whole: ScanNet's largest meshes are ~200 MB with ~10^6 vertices; face indices are int.
inline constexpr uint64_t kMaxPlyFileBytes = 4ull << 30;
inline constexpr uint64_t kMaxPlyHeaderBytes = 1ull << 20;  // real headers are < 1 KB, comments included
inline constexpr uint64_t kMaxPlyVertices = 1ull << 27;
inline constexpr uint64_t kMaxPlyFaces = 1ull << 28;
// Items of one list property (corners of one face; polygons are fan-split): meshes have 3 or 4.
inline constexpr uint64_t kMaxPlyListLength = 1024;

// safetensors: the header length is the reference implementation's limit (100 MB); the bundled model is
// ~10 MB and PlanarRecon's weights ~100 MB; tensors of the networks here have rank <= 5, and one
// dimension of 2^32 is beyond any of their layers.
inline constexpr uint64_t kMaxSafetensorsHeaderBytes = 100ull << 20;
inline constexpr uint64_t kMaxSafetensorsFileBytes = 16ull << 30;
inline constexpr uint64_t kMaxTensorRank = 8;
inline constexpr uint64_t kMaxTensorDimension = 1ull << 32;

// planes.json: a scene has hundreds of planes (the decoder keeps at most its query count, <= 4096). A
// plane's outline has at most a few thousand corners (a raster outline, collinear corners dropped); ear
// clipping takes time quadratic in a loop's corners (cubic at worst), so the per-plane and per-file counts
// bound the reader's and the exporters' triangulation.
inline constexpr uint64_t kMaxPlanes = 1ull << 16;
inline constexpr uint64_t kMaxPlanePolygonVertices = 1ull << 13;    // over all of one plane's loops
inline constexpr uint64_t kMaxPolygonVerticesPerFile = 1ull << 20;  // over all planes

// Fragment volumes (the fragment config): PlanarRecon's is 96³; 512 per axis (2^27 voxels in all) bounds
// the dense grids the coarse-to-fine network and the ground truth allocate per fragment.
inline constexpr int kMaxFragmentVoxelsPerAxis = 512;
// Keyframes per fragment: PlanarRecon uses 9; every view is back-projected into every level.
inline constexpr int kMaxViewsPerFragment = 256;

// "<source>: <what> is <value>, over the limit of <limit> (engine/util/input_limits.h)".
inline Error input_limit_error(const std::string& source, const std::string& what, uint64_t value,
                               uint64_t limit) {
  return Error(source + ": " + what + " is " + std::to_string(value) + ", over the limit of " +
               std::to_string(limit) + " (engine/util/input_limits.h)");
}

// Throws input_limit_error when the file at `path` is larger than `limit` bytes (a file that cannot be
// sized is left to the reader's own open error).
inline void check_file_size(const std::string& path, uint64_t limit,
                            const std::string& what = "the file size") {
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > limit) throw input_limit_error(path, what + " (bytes)", size, limit);
}

}  // namespace uniplane::limits
