// The op families declared to the op harness (tests/support/op_harness.h), one declaration file each in
// tests/ops/. A new family adds its file and one line to op_families().
#pragma once

#include <vector>

#include "tests/support/op_harness.h"

namespace uniplane::test {

OpFamily attention_family();            // tests/ops/attention.cpp
OpFamily bilinear_sample_family();      // tests/ops/bilinear_sample.cpp
OpFamily conv2d_family();               // tests/ops/conv2d.cpp
OpFamily elementwise_family();          // tests/ops/elementwise.cpp
OpFamily layer_norm_family();           // tests/ops/layer_norm.cpp
OpFamily linear_family();               // tests/ops/linear.cpp
OpFamily losses_family();               // tests/ops/losses.cpp
OpFamily point_voxel_family();          // tests/ops/point_voxel.cpp
OpFamily positional_encoding_family();  // tests/ops/positional_encoding.cpp
OpFamily reduce_family();               // tests/ops/reduce.cpp
OpFamily softmax_family();              // tests/ops/softmax.cpp
OpFamily upsample_family();             // tests/ops/upsample.cpp

std::vector<OpFamily> op_families();

}  // namespace uniplane::test
