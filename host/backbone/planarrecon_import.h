// Loads PlanarRecon / torchvision weights into the backbone (host/backbone/mnasnet_fpn.h), batch norms
// unfolded (the module folds them itself in eval mode). The file is a safetensors export of PlanarRecon's
// state dict (names with or without the "backbone2d." prefix), torch layouts:
//   <conv>.weight  Cout x Cin/groups x k x k (OIHW); transposed to Cout x k x k x Cin/groups here
//   <bn>.weight, <bn>.bias, <bn>.running_mean, <bn>.running_var  Cout; <bn> is the conv's index + 1
//     (conv0.0 -> conv0.1, ...layers.3 -> ...layers.4); running_var must be >= 0
//   <bn>.num_batches_tracked  optional, one element of any dtype, torch's I64 included, held exactly by F32
//     (safetensors_values.h); 0 when absent
//   weights and norm tensors: F32, F16, BF16 or F64, converted to F32 (nn::read_f32)
//   inner1/inner2.{weight,bias}, out1/out2/out3.weight  (the FPN has no norms)
// Every tensor is checked (present, dtype, shape) before anything is uploaded; errors name the file and
// the tensor. The arena is touch()ed afterwards, so the next eval forward refolds.
#pragma once

#include <string>

#include "host/backbone/mnasnet_fpn.h"

namespace uniplane::backbone {

void import_planarrecon_weights(const std::string& path, MnasFpn& net);

}  // namespace uniplane::backbone
