// The photo-consistency input of the coarse-to-fine levels (PipelineConfig::photo_consistency): per
// level, the fragment's keyframe colours at a resolution matched to the level's voxels, so that the
// level input carries the mean and std over the views of the raw colours at each voxel
// (volume_net::LevelImages::colour). At a voxel on a surface every view sees the same texture, so the
// colour std is small; in front of or behind it the views see different points. The backbone's features
// carry the same cue only once it has learned features that match across views; this one needs no
// training.
//
// Colours: the images' RGB in [0, 1] (FragmentInputs::images undone with image_statistics()), each view's
// channels divided by that view's mean of the channel, so a change of exposure or white balance between
// views (a hand-held camera's) does not read as a mismatch. Level l's colours are the images shrunk by
// factors[l] (the level's stride: one pixel per finest voxel at the finest level, area averaging), with
// K mapped to the shrunk image's pixel centres: f' = f / s, c' = (c + 0.5) / s − 0.5.
#pragma once

#include <vector>

#include "host/pipeline/fragment_inputs.h"
#include "host/volume_net/coarse_to_fine.h"

namespace uniplane::pipeline {

// Host reference and implementation in one: the (V, H / s, W / s, 3) gain-normalised colours of the
// (V, H, W, 3) normalised images for a shrink factor s that divides H and W, row-major floats.
std::vector<float> photo_consistency_colours(const std::vector<float>& images, int views, int height,
                                             int width, int factor);

// Sets colour and colour_views of each level of `levels` (strides[l] its shrink factor) from the
// fragment's images and cameras. Reads in.images back to the host, so they must hold their values (no
// device writes to them still pending); the colours are computed there, a few hundred thousand floats.
void add_photo_consistency(vk::Context& ctx, const FragmentInputs& in, const std::vector<int>& strides,
                           std::vector<volume_net::LevelImages>& levels);

}  // namespace uniplane::pipeline
