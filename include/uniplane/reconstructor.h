// UniPlane as a library: posed RGB frames in, one at a time; the planes of the scene out, in the caller's
// own world frame. This header is the whole public API (plus uniplane::Error from engine/util/error.h).
//
//   uniplane::Reconstructor rec(app_device, options);        // or Reconstructor(options): its own device
//   for (each frame) rec.add_frame(frame);                   // keyframes picked online, fragments run
//   rec.finish();                                            // the last, partial fragment
//   for (const uniplane::Plane& p : rec.planes()) ...        // n·x + d = 0 in the poses' frame
//
// Frames. Every frame gives an 8-bit colour image, a camera-to-world pose (OpenCV camera: x right, y down,
// z forward; metres) and the 3x3 intrinsics K in pixels of that image; depth is optional and only helps
// fix the world's up direction and floor (below). All frames must have the image size of the first. A
// frame becomes a keyframe when its optical axis turned more than 15° or its centre moved more than 0.10 m
// since the last keyframe (the model's fragment settings); every 9 keyframes make a fragment, which runs
// through the network inside the add_frame call that completes it; finish() runs the unfinished tail.
// A bad frame (non-finite or non-rigid pose, bad K, a null image, another image size) throws
// uniplane::Error naming the frame and the rule broken and leaves the reconstructor as it was.
//
// World frame. The network works in a z-up world with the floor near z = 0. The reconstructor fixes that
// alignment (a rotation taking the caller's up to +z, then a vertical shift) once, when the first
// fragment is complete (or at finish()), from WorldFrame: the caller's up vector when given, else an
// estimate from the camera poses of every frame so far (refined with the depth of the keyframes so far,
// when they have depth); the floor as WorldFrame::floor says. The alignment never changes afterwards.
// Every plane and matrix this API returns is in the caller's frame (the frame of the poses passed in).
//
// Devices and ownership. Reconstructor(options) creates and owns its own VkInstance and VkDevice.
// Reconstructor(AppDevice, options) adopts the application's handles: it creates command pools, buffers,
// pipelines and fences on the app's VkDevice and destroys exactly those; it never destroys the instance,
// the device, the queue or any semaphore or buffer the app passes. The app's handles must outlive the
// reconstructor. Create the device with the extensions and feature chain of DeviceRequirements (the
// engine uses only what AppDevice says was enabled; timeline semaphores need the Vulkan 1.2
// timelineSemaphore feature).
//
// Queue and semaphores. The reconstructor submits to the adopted queue only from inside its own calls
// (the constructor included) and waits for its work before each call returns. The app must not submit to that
// same VkQueue from another thread while a call runs (Vulkan requires queue submissions to be externally
// synchronised; give the engine its own queue_index to avoid that). GpuSync interleaves the engine's work
// with the app's: the engine's first submission of a call waits (on the GPU) for every `wait` timeline value,
// and a last submission signals every `signal` value once all the call's work on the queue has completed.
// Waits that no one ever signals block the call forever, as they would block any Vulkan queue. A call that
// throws signals nothing (the engine no longer touches the frame's buffer then): the app must not wait
// for those values. An error inside a fragment's network run (a device lost, out of memory) leaves the
// reconstructor in an unspecified state: destroy it.
//
// Memory. Frames given as host memory are copied during add_frame; the caller may reuse its buffers when
// add_frame returns. Frames given as the app's VkBuffer are copied by the engine's queue into its own
// staging memory after the `wait` values (the buffer needs VK_BUFFER_USAGE_TRANSFER_SRC_BIT); the app
// may overwrite it once `signal` is reached (or add_frame returned). The reconstructor keeps the images of
// the current fragment's keyframes (at most 9 colour images at the input size) and the poses of the
// frames seen before the alignment is fixed; the plane map grows with the scene.
//
// Threads. No global state: reconstructors are independent of each other (each has its own engine
// context, even on one adopted device), except that two on the same VkQueue must not run calls at the
// same time (the queue rule above). One reconstructor is not thread-safe: call it from one thread at a
// time. Callbacks run on the calling thread, inside add_frame / finish.
#pragma once

#include <vulkan/vulkan.h>

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/util/error.h"  // uniplane::Error, the type of every error thrown here

namespace uniplane {

using Vector3 = std::array<double, 3>;
using Matrix3 = std::array<double, 9>;   // row-major
using Matrix4 = std::array<double, 16>;  // row-major

// How pixels are laid out in memory (8 bits per channel; alpha is ignored).
enum class PixelFormat { rgb8, rgba8, bgr8, bgra8 };

// A colour image in host memory: `height` rows of `row_bytes` bytes (0: tightly packed).
struct HostImage {
  const void* pixels = nullptr;
  int width = 0, height = 0;
  size_t row_bytes = 0;
  PixelFormat format = PixelFormat::rgb8;
};

// A colour image in the app's VkBuffer on the adopted device (with VK_BUFFER_USAGE_TRANSFER_SRC_BIT):
// `height` rows of `row_bytes` bytes (0: tightly packed) from `offset`.
struct BufferImage {
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceSize offset = 0;
  int width = 0, height = 0;
  size_t row_bytes = 0;
  PixelFormat format = PixelFormat::rgb8;
};

// Depth in metres (32-bit float, 0 or non-finite = no depth) with the depth camera's intrinsics, registered
// to the colour camera's pose.
struct HostDepth {
  const float* metres = nullptr;
  int width = 0, height = 0;
  size_t row_bytes = 0;  // 0: tightly packed
  Matrix3 K{};
};

struct Frame {
  HostImage image;     // the colour image in host memory, or ...
  BufferImage buffer;  // ... in the app's VkBuffer (exactly one of the two is set)
  Matrix4 camera_to_world{};
  Matrix3 K{};                     // colour intrinsics, pixels of the colour image
  std::optional<HostDepth> depth;  // optional: only for the alignment (see "World frame")
};

// A timeline semaphore value of the app (VK_SEMAPHORE_TYPE_TIMELINE on the adopted device).
struct TimelineValue {
  VkSemaphore semaphore = VK_NULL_HANDLE;
  uint64_t value = 0;
};
struct GpuSync {
  std::vector<TimelineValue> wait;    // the call's first submission waits for these
  std::vector<TimelineValue> signal;  // signalled when all of the call's work has completed
};

// How the caller's world maps to the engine's z-up world (see "World frame").
struct WorldFrame {
  std::optional<Vector3> up;  // the caller's up direction (any length > 0); empty: estimated
  enum class Floor {
    automatic,      // depth when keyframes had depth, else camera_height
    depth,          // the lowest upward-facing surface the depth saw (falls back to camera_height)
    camera_height,  // the median camera is camera_height_m above the floor
    given,          // the floor is at height floor_height_m along up (0 with up = +z: z = 0 is the floor)
  };
  Floor floor = Floor::automatic;
  double camera_height_m = 1.5;
  double floor_height_m = 0;
};

struct Plane {
  int id = 0;        // stable over the video
  Vector3 normal{};  // unit; the plane is normal·x + offset = 0
  double offset = 0;
  Vector3 centroid{};  // of the mesh, area-weighted
  double area_m2 = 0;
  double score = 0;                            // detection confidence
  std::vector<Vector3> vertices;               // triangle mesh of the plane's extent
  std::vector<std::array<int, 3>> faces;       // counter-clockwise seen from the side the normal points to
  std::vector<std::vector<Vector3>> outlines;  // boundary loops
  std::vector<int> fragments;                  // the fragments that saw it
};

// After each fragment: what it found and the whole map so far (caller's frame).
struct FragmentReport {
  int fragment = 0;                         // 0, 1, ... in the order they ran
  std::vector<size_t> keyframes;            // frame numbers (0 = the first add_frame) of its views
  int64_t voxels = 0, keys = 0;             // finest voxels and the decoder's keys
  int64_t planes_found = 0;                 // planes the fragment found
  int64_t planes_tracked = 0;               // of them, continuing a plane of the map
  double ms = 0;                            // wall clock of the fragment
  const std::vector<Plane>* map = nullptr;  // valid during the callback only
};

struct ReconstructorOptions {
  // Trained weights (.safetensors with their config); empty: the bundled model found beside the
  // library (bundled_model_path()). Error when there is none.
  std::string weights;
  // Non-empty: random weights of this network preset ("tiny", "cpu", "small") instead of trained weights,
  // seeded with `seed`. Only for smoke tests: the planes are meaningless.
  std::string random_weights_preset;
  uint64_t seed = 0;            // random weights and the decoder's key subsets
  std::string fragment_config;  // keyframe and volume parameters (JSON file); empty: the model's
  WorldFrame world;
  bool tracking = true;       // feed the map's planes back as track queries
  int min_plane_voxels = 10;  // planes with fewer voxels are left out of planes()
  std::function<void(const FragmentReport&)> on_fragment;  // after each fragment that ran
  // Own device only (ignored when adopting): device index or name substring, validation layer.
  std::string device;
  bool validation = false;
  std::string pipeline_cache_dir;  // where compiled pipelines are kept between runs; empty: memory only
};

// The app's Vulkan handles for the reconstructor to use (never destroyed by it).
struct AppDevice {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical_device = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t queue_family = 0;  // a family with compute
  uint32_t queue_index = 0;
  bool instance_debug_utils = false;           // the instance enabled VK_EXT_debug_utils
  std::vector<std::string> device_extensions;  // what the device was created with
  const void* enabled_features = nullptr;      // the VkPhysicalDeviceFeatures2 chain it was created with
};

// What to enable on a device the app creates for the engine: every extension and feature the engine can
// use that the physical device supports. Chain features() into VkDeviceCreateInfo::pNext and enable
// extensions(); pass the same lists in AppDevice.
class DeviceRequirements {
 public:
  explicit DeviceRequirements(VkPhysicalDevice physical_device);
  ~DeviceRequirements();
  DeviceRequirements(const DeviceRequirements&) = delete;  // features() points into this object
  DeviceRequirements& operator=(const DeviceRequirements&) = delete;
  const std::vector<const char*>& extensions() const;
  const std::vector<std::string>& extension_names() const;
  const VkPhysicalDeviceFeatures2* features() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// The bundled model: <prefix>/share/uniplane/models/uniplane-cpu.safetensors of the prefix the package was
// configured for (CMAKE_INSTALL_PREFIX; the package is not relocatable, else pass the file as
// ReconstructorOptions::weights, e.g. find_package's UniPlane_BUNDLED_MODEL), else the source tree the
// library was built from; "" when there is none.
std::string bundled_model_path();

class Reconstructor {
 public:
  explicit Reconstructor(const ReconstructorOptions& options = {});
  Reconstructor(const AppDevice& device, const ReconstructorOptions& options = {});
  ~Reconstructor();
  Reconstructor(Reconstructor&&) noexcept;
  Reconstructor& operator=(Reconstructor&&) noexcept;

  // Adds the next frame; returns true when it became a keyframe. Runs a fragment when this keyframe
  // completes one (then on_fragment fires before the call returns).
  bool add_frame(const Frame& frame, const GpuSync& sync = {});
  // Runs the unfinished fragment (if it has at least 2 keyframes) and fixes the alignment if no fragment
  // did. Frames may still be added afterwards; they start a new fragment.
  void finish(const GpuSync& sync = {});

  // The map's planes in the caller's frame (planes with fewer than min_plane_voxels voxels left out).
  std::vector<Plane> planes() const;

  size_t frames() const;
  size_t keyframes() const;
  size_t fragments() const;  // fragments that ran
  // The engine's z-up world from the caller's world (row-major), once fixed (nullopt before).
  std::optional<Matrix4> engine_from_world() const;
  // The checkpoint the network was loaded from ("" with random weights).
  const std::string& weights() const;
  // The input size the network resizes every keyframe to (the model's backbone size).
  std::array<int, 2> network_image_size() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace uniplane
