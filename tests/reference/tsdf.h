// Double-precision CPU reference of TSDF integration (engine/ops/tsdf.h): the same projective update,
// voxel by voxel. It also marks voxels whose outcome a float computation may legitimately decide the
// other way (the projection within `margin` pixels of a pixel boundary or the image edge, sdf within
// `margin_m` of −behind or of +trunc (where colour starts or stops being fused), z near 0); tests compare
// only unmarked voxels and check that few are marked. Colour averages need no margin: they are ratios of
// small integers, which float division rounds exactly enough.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/ops/tsdf.h"

namespace uniplane::ref {

struct TsdfReference {
  ops::TsdfGrid grid;
  ops::TsdfOptions options;
  std::vector<double> tsdf;    // starts at 1
  std::vector<double> weight;  // starts at 0
  std::vector<uint32_t> color;
  std::vector<double> color_weight;
  std::vector<uint8_t> ambiguous;  // sticky: 1 once any update of the voxel was borderline

  TsdfReference(const ops::TsdfGrid& g, const ops::TsdfOptions& o);
  // depth: row-major (height, width) metres; color: packed 0x00BBGGRR or empty.
  void integrate(const std::vector<float>& depth, int width, int height, const ops::TsdfView& view,
                 const std::vector<uint32_t>& color = {}, double margin_px = 1e-4, double margin_m = 1e-5);
};

}  // namespace uniplane::ref
