// Dense TSDF volume fused from depth maps on the GPU (KinectFusion / andyzeng tsdf-fusion style): one
// dispatch per depth map (and per slab of the volume) updates every voxel with the projective signed
// distance sdf = depth − z of its sample point, truncated to [−trunc, trunc] and averaged with running
// weights. Optionally also averages an RGB colour per voxel. Deterministic: every voxel is written by
// exactly one invocation per dispatch, in frame order.
//
// Conventions: voxel (i, j, k) samples the world point origin + (i, j, k) · voxel_size (the origin is the
// centre of voxel 0, no half-voxel offset, as PlanarRecon/NeuralRecon place their voxels). Storage is
// x fastest, then y, then z: linear index (k · ny + j) · nx + i. Camera is OpenCV (x right, y down,
// z forward); pixel (u, v) is the square centred on integer coordinates, and a voxel takes the depth of
// the nearest pixel, u = floor(fx·x/z + cx + 0.5).
//
// Large volumes are split into slabs of whole z-layers, each its own buffer no larger than the device's
// maxStorageBufferRange and maxTexelBufferElements (lavapipe: 128 MiB, i.e. 32 M voxels per slab), so a
// 5 m room at 2 cm (15.6 M voxels, 125 MB of tsdf + weight) fits on any device.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "engine/tensor.h"

namespace uniplane::ops {

struct TsdfGrid {
  std::array<double, 3> origin{0, 0, 0};  // world position of voxel (0, 0, 0), metres
  double voxel_size = 0.02;               // metres
  std::array<int64_t, 3> dims{0, 0, 0};   // voxels along x, y, z

  int64_t voxel_count() const { return dims[0] * dims[1] * dims[2]; }
};

struct TsdfOptions {
  double truncation = 0.08;  // metres; tsdf = clamp(sdf / truncation, ≤ 1), voxels with sdf < −trunc skipped
  // Behind the surface: voxels with sdf < −behind_truncation are skipped (0: the truncation; at most the
  // truncation), and with behind_dropoff an update at sdf < 0 weighs 1 + sdf / truncation instead of 1.
  // Both keep grazing views of convex edges from rounding them off (see shaders/tsdf/integrate_body.glsl).
  double behind_truncation = 0;
  bool behind_dropoff = false;
  bool color = false;    // also fuse a packed RGB colour per voxel
  float max_weight = 0;  // cap on the running weight (KinectFusion W_max); 0: no cap
  // Voxels per slab (whole z-layers); 0: as many as the device's buffer limits allow. Tests set it
  // small to exercise the split.
  int64_t max_slab_voxels = 0;
};

// One view: row-major 3x3 intrinsics K and row-major 4x4 camera-to-world pose.
struct TsdfView {
  std::array<double, 9> K{};
  std::array<double, 16> camera_to_world{};
};

// The fused volume brought to the host: tsdf in [−1, 1] (1 where never observed), weight (0 = never
// observed), colour as 0x00BBGGRR (R in the low byte) when fused with colour, else empty.
struct TsdfHostVolume {
  TsdfGrid grid;
  double truncation = 0;
  std::vector<float> tsdf;
  std::vector<float> weight;
  std::vector<uint32_t> color;

  int64_t index(int64_t i, int64_t j, int64_t k) const { return (k * grid.dims[1] + j) * grid.dims[0] + i; }
};

class TsdfVolume {
 public:
  // Allocates the slabs and records nothing; call reset() before the first integrate().
  TsdfVolume(vk::Context& ctx, const TsdfGrid& grid, const TsdfOptions& options = {});

  // tsdf = 1, weight = 0, colour = 0.
  void reset(vk::Recorder& rec);
  // Fuses one depth map: `depth` is (H, W) f32 metres (0 or negative = no depth); `color` is (H, W) u32
  // 0x00BBGGRR registered to the depth image, required exactly when the volume fuses colour.
  void integrate(vk::Recorder& rec, const Tensor& depth, const TsdfView& view, const Tensor& color = {});
  // Downloads every slab (after the recorder's work has completed).
  TsdfHostVolume download() const;

  const TsdfGrid& grid() const { return grid_; }
  const TsdfOptions& options() const { return options_; }
  int slab_count() const { return int(slabs_.size()); }
  int64_t slab_layers() const { return layers_per_slab_; }  // z-layers per slab (the last may have fewer)

 private:
  struct Slab {
    int64_t z0 = 0, nz = 0;
    Tensor tsdf, weight, color, color_weight;
  };
  vk::Context& ctx_;
  TsdfGrid grid_;
  TsdfOptions options_;
  int64_t layers_per_slab_ = 0;
  std::vector<Slab> slabs_;
};

// Packs 8-bit RGB (3 bytes per pixel) into the u32 colour layout integrate() expects.
std::vector<uint32_t> pack_rgb8(const uint8_t* rgb, size_t pixels);

}  // namespace uniplane::ops
