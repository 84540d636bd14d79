// Planes drawn over a photo of the scene: each pixel's ray from the camera hits the nearest plane
// polygon in front of it, whose id colour (instance_color, as in plane_render.h) is blended onto the
// pixel; plane borders in the image are drawn in full colour. For people to judge a reconstruction
// against what the camera saw.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <string>

#include "host/planes/plane_set.h"

namespace uniplane::host {

struct PlaneOverlayOptions {
  double alpha = 0.5;    // weight of the plane colour in the blend
  bool outlines = true;  // draw the borders between planes (and background) unblended
};

struct PlaneOverlay {
  cv::Mat rgb;         // CV_8UC3, RGB order, the size of the photo
  size_t covered = 0;  // pixels that show a plane
};

// `rgb`: CV_8UC3 in RGB order; `K`: its pixel intrinsics; `camera_to_world`: the camera's pose (OpenCV
// axes: x right, y down, z forward) in the frame of `set`. Planes are their polygons, or their mesh
// triangles when they have no polygon. Throws Error for an empty image or a non-RGB8 one.
PlaneOverlay overlay_planes(const cv::Mat& rgb, const PlaneSet& set, const Eigen::Matrix3d& K,
                            const Eigen::Matrix4d& camera_to_world, const PlaneOverlayOptions& options = {});

// Writes an RGB8 image (CV_8UC3, RGB order) as PNG, atomically. Throws Error naming the path.
void write_rgb_png(const std::string& path, const cv::Mat& rgb);

}  // namespace uniplane::host
