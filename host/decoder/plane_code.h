// The plane code of a finest voxel: its own plane prediction (normal a, offset o, centre vector c from the
// sparse U-Net's heads, host/planes/planes_from_masks.h conventions) as fixed features the plane decoder
// can read beside ξ (PlaneDecoderConfig::plane_code).
//
// With â = a/|a|, x̃ = x − m (m = the fragment volume's centre, so the code does not depend on where the
// fragment sits in the world), the surface point q̃ = x̃ + s·o·â (s = offset_scale_m) and d̃ = −â·q̃:
//   k = [â_x², â_y², â_z², √2·â_x·â_y, √2·â_x·â_z, √2·â_y·â_z,   (the entries of ââᵀ: sign-free, |.| = 1)
//        d̃·â,                                                   (3: sign-free, the plane's closest point)
//        w·(x̃ + c),                                             (3: the vote for the plane's centre)
//        |k_0..11|², 1]                                         (2: for the quadratic, see below)
// Every entry is the same for the voxels of one plane whatever sign each voxel gives its normal. For a
// query with plane code p, −|k − p|² = 2·k·p − |k|² − |p|² is linear in k (coefficients 2p, −1 on |k|²,
// −|p|² on the constant), so a mask logit e·[ξ, k] can hold a plane distance exactly. A voxel whose normal
// prediction is below 1e-6 in length gets a zero code but for the constant.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace uniplane::decoder {

constexpr int64_t kPlaneCodeChannels = 14;

struct PlaneCodeOptions {
  double offset_scale_m = 0.12;  // s: PlanarRecon's distance scale, as the offset targets use
  double centre_weight = 0.5;    // w: the centre vote counts less than the plane itself
};

// positions (N, 3) metres, normal (N, 3), offset (N), center (N, 3), row-major; volume_centre m. Returns
// (N, kPlaneCodeChannels) row-major. Throws Error when the sizes disagree or a value is not finite.
std::vector<float> plane_code(std::span<const float> positions, std::span<const float> normal,
                              std::span<const float> offset, std::span<const float> center,
                              const std::array<double, 3>& volume_centre,
                              const PlaneCodeOptions& options = {});

}  // namespace uniplane::decoder
