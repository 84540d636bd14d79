#include "tests/ops/families.h"

namespace uniplane::test {

std::vector<OpFamily> op_families() {
  return {attention_family(),           bilinear_sample_family(), conv2d_family(),  elementwise_family(),
          layer_norm_family(),          linear_family(),          losses_family(),  point_voxel_family(),
          positional_encoding_family(), reduce_family(),          softmax_family(), upsample_family()};
}

}  // namespace uniplane::test
