// tinygltf's implementation, compiled once with the configuration of host/export/gltf.h, plus the
// OpenCV image loader that replaces stb_image.
#define TINYGLTF_IMPLEMENTATION
#include "host/export/gltf.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstring>

#include "engine/util/error.h"

namespace uniplane::host {

namespace {

bool decode_image(tinygltf::Image* image, const int image_index, std::string* err, std::string* /*warn*/,
                  int /*req_width*/, int /*req_height*/, const unsigned char* bytes, int size,
                  void* /*user*/) {
  const cv::Mat encoded(1, size, CV_8U, const_cast<unsigned char*>(bytes));
  const cv::Mat decoded = cv::imdecode(encoded, cv::IMREAD_UNCHANGED);
  if (decoded.empty() || decoded.depth() != CV_8U) {
    if (err) *err += "image " + std::to_string(image_index) + ": cannot decode it as an 8-bit PNG or JPEG\n";
    return false;
  }
  cv::Mat rgba;
  switch (decoded.channels()) {
    case 1:
      cv::cvtColor(decoded, rgba, cv::COLOR_GRAY2RGBA);
      break;
    case 3:
      cv::cvtColor(decoded, rgba, cv::COLOR_BGR2RGBA);
      break;
    case 4:
      cv::cvtColor(decoded, rgba, cv::COLOR_BGRA2RGBA);
      break;
    default:
      if (err) *err += "image " + std::to_string(image_index) + ": unsupported channel count\n";
      return false;
  }
  image->width = rgba.cols;
  image->height = rgba.rows;
  image->component = 4;
  image->bits = 8;
  image->pixel_type = TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE;
  image->image.resize(size_t(rgba.total()) * 4);
  for (int y = 0; y < rgba.rows; ++y)
    std::memcpy(image->image.data() + size_t(y) * size_t(rgba.cols) * 4, rgba.ptr(y), size_t(rgba.cols) * 4);
  return true;
}

}  // namespace

void use_opencv_image_loader(tinygltf::TinyGLTF& loader) {
  loader.SetImageLoader(&decode_image, nullptr);
}

tinygltf::Model load_glb(const std::string& path) {
  tinygltf::TinyGLTF loader;
  use_opencv_image_loader(loader);
  tinygltf::Model model;
  std::string err, warn;
  if (!loader.LoadBinaryFromFile(&model, &err, &warn, path))
    throw Error(path + ": tinygltf cannot load it as .glb: " + (err.empty() ? warn : err));
  return model;
}

}  // namespace uniplane::host
