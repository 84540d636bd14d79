// The tape-aware wrappers of the engine's op families, one header per family:
// engine/nn/functional_<family>.{h,cpp} holds every wrapper of the ops in engine/ops/<family>.h, each
// named after its op (nn::X wraps ops::X, or ops::X_forward / X_backward; a loss keeps its `_loss`
// suffix). Each runs the forward; when `tape` is non-null and an input requires grad, it records a closure
// that calls the op's backward functions with gradient targets from the tape (engine/nn/tape_grads.h).
// With tape == nullptr nothing is recorded or allocated beyond the forward's own outputs.
//
// This header includes them all, for code that uses many; code that uses one family includes its header.
#pragma once

#include "engine/nn/functional_attention.h"
#include "engine/nn/functional_backproject.h"
#include "engine/nn/functional_batch_norm.h"
#include "engine/nn/functional_bilinear_sample.h"
#include "engine/nn/functional_conv2d.h"
#include "engine/nn/functional_elementwise.h"
#include "engine/nn/functional_layer_norm.h"
#include "engine/nn/functional_linear.h"
#include "engine/nn/functional_losses.h"
#include "engine/nn/functional_point_voxel.h"
#include "engine/nn/functional_positional_encoding.h"
#include "engine/nn/functional_raster.h"
#include "engine/nn/functional_rows.h"
#include "engine/nn/functional_sparse.h"
#include "engine/nn/functional_upsample.h"
#include "engine/nn/functional_volume.h"
