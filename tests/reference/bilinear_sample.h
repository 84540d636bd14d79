// Double-precision references of ops::bilinear_sample (engine/ops/bilinear_sample.h): the same pixel-centre
// convention (texel i at coordinate i), padding and floor-side derivative at integer coordinates.
#pragma once

#include <cstdint>
#include <vector>

namespace uniplane::ref {

struct BilinearShape {
  int64_t n, h, w, c, p;
  bool border = false;  // border padding (clamp the point), else zeros
};

// image (n, h, w, c), points (n, p, 2) -> (n, p, c).
std::vector<double> bilinear_sample(const BilinearShape& s, const std::vector<double>& image,
                                    const std::vector<double>& points);
// (n, p): 1 where the point lies in [0, w-1] x [0, h-1].
std::vector<double> bilinear_valid(const BilinearShape& s, const std::vector<double>& points);

// dL/dimage (n, h, w, c) and dL/dpoints (n, p, 2) given dL/dout (n, p, c).
std::vector<double> bilinear_sample_grad_image(const BilinearShape& s, const std::vector<double>& points,
                                               const std::vector<double>& grad_out);
std::vector<double> bilinear_sample_grad_points(const BilinearShape& s, const std::vector<double>& image,
                                                const std::vector<double>& points,
                                                const std::vector<double>& grad_out);

}  // namespace uniplane::ref
