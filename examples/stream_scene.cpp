// A headless Vulkan application that embeds UniPlane: it creates its own VkInstance and VkDevice (with
// what uniplane::DeviceRequirements asks for), hands them to a uniplane::Reconstructor, streams a scene
// folder's frames through a VkBuffer of its own (timeline semaphore handshakes around every frame) and
// prints the planes, in the scene's own world frame.
//
//   stream_scene SCENE_DIR [--weights FILE] [--max-frames N]
//
// SCENE_DIR: a `uniplane synth` scene (ScanNet layout: color/<i>.jpg, pose/<i>.txt,
// intrinsic/intrinsic_color.txt) or a 7-Scenes folder (frame-%06d.color.png, frame-%06d.pose.txt,
// frame-%06d.depth.png, camera-intrinsics.txt).
#include <uniplane/reconstructor.h>
#include <vulkan/vulkan.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

void check(VkResult r, const char* what) {
  if (r != VK_SUCCESS) throw std::runtime_error(std::string(what) + " failed: VkResult " + std::to_string(r));
}

std::vector<double> read_numbers(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path.string());
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

struct SceneFrame {
  fs::path color, depth, pose;
};

// The frames of either layout, in order, and the colour intrinsics.
struct SceneFiles {
  std::vector<SceneFrame> frames;
  uniplane::Matrix3 K{};
  bool seven_scenes = false;
};

SceneFiles list_scene(const fs::path& dir) {
  SceneFiles s;
  if (fs::is_directory(dir / "color")) {  // ScanNet layout: numbered files
    for (int i = 0;; ++i) {
      const fs::path color = dir / "color" / (std::to_string(i) + ".jpg");
      if (!fs::exists(color)) break;
      s.frames.push_back({color, {}, dir / "pose" / (std::to_string(i) + ".txt")});
    }
    const std::vector<double> k = read_numbers(dir / "intrinsic" / "intrinsic_color.txt");  // 4x4
    if (k.size() != 16) throw std::runtime_error("intrinsic_color.txt must hold a 4x4 matrix");
    s.K = {k[0], k[1], k[2], k[4], k[5], k[6], k[8], k[9], k[10]};
  } else {  // 7-Scenes
    s.seven_scenes = true;
    std::vector<fs::path> colors;
    for (const auto& e : fs::directory_iterator(dir))
      if (e.path().string().ends_with(".color.png")) colors.push_back(e.path());
    std::sort(colors.begin(), colors.end());
    for (const fs::path& c : colors) {
      const std::string stem = c.string().substr(0, c.string().size() - std::strlen(".color.png"));
      s.frames.push_back({c, stem + ".depth.png", stem + ".pose.txt"});
    }
    const std::vector<double> k = read_numbers(dir / "camera-intrinsics.txt");
    if (k.size() != 9) throw std::runtime_error("camera-intrinsics.txt must hold a 3x3 matrix");
    std::copy(k.begin(), k.end(), s.K.begin());
  }
  if (s.frames.empty()) throw std::runtime_error(dir.string() + ": no frames found");
  return s;
}

// The application's own Vulkan objects: instance, device, queue, a host-visible frame buffer and a
// timeline semaphore. It destroys them; the reconstructor never does.
struct App {
  VkInstance instance = VK_NULL_HANDLE;
  VkPhysicalDevice physical = VK_NULL_HANDLE;
  VkDevice device = VK_NULL_HANDLE;
  uint32_t family = 0;
  std::unique_ptr<uniplane::DeviceRequirements> requirements;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
  VkSemaphore timeline = VK_NULL_HANDLE;

  App() {
    VkApplicationInfo ai{VK_STRUCTURE_TYPE_APPLICATION_INFO};
    ai.pApplicationName = "uniplane-stream-scene";
    ai.apiVersion = VK_API_VERSION_1_2;
    VkInstanceCreateInfo ii{VK_STRUCTURE_TYPE_INSTANCE_CREATE_INFO};
    ii.pApplicationInfo = &ai;
    check(vkCreateInstance(&ii, nullptr, &instance), "vkCreateInstance");
    uint32_t n = 0;
    vkEnumeratePhysicalDevices(instance, &n, nullptr);
    if (n == 0) throw std::runtime_error("no Vulkan device");
    std::vector<VkPhysicalDevice> devices(n);
    vkEnumeratePhysicalDevices(instance, &n, devices.data());
    physical = devices[0];
    uint32_t nf = 0;
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &nf, nullptr);
    std::vector<VkQueueFamilyProperties> families(nf);
    vkGetPhysicalDeviceQueueFamilyProperties(physical, &nf, families.data());
    family = nf;
    for (uint32_t f = 0; f < nf && family == nf; ++f)
      if (families[f].queueFlags & VK_QUEUE_COMPUTE_BIT) family = f;
    if (family == nf) throw std::runtime_error("no compute queue");

    requirements = std::make_unique<uniplane::DeviceRequirements>(physical);
    const float priority = 1.0f;
    VkDeviceQueueCreateInfo qi{VK_STRUCTURE_TYPE_DEVICE_QUEUE_CREATE_INFO};
    qi.queueFamilyIndex = family;
    qi.queueCount = 1;
    qi.pQueuePriorities = &priority;
    VkDeviceCreateInfo di{VK_STRUCTURE_TYPE_DEVICE_CREATE_INFO};
    di.pNext = requirements->features();  // the engine's features, timeline semaphores among them
    di.queueCreateInfoCount = 1;
    di.pQueueCreateInfos = &qi;
    di.enabledExtensionCount = uint32_t(requirements->extensions().size());
    di.ppEnabledExtensionNames = requirements->extensions().data();
    check(vkCreateDevice(physical, &di, nullptr, &device), "vkCreateDevice");

    VkSemaphoreTypeCreateInfo ti{VK_STRUCTURE_TYPE_SEMAPHORE_TYPE_CREATE_INFO};
    ti.semaphoreType = VK_SEMAPHORE_TYPE_TIMELINE;
    VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
    si.pNext = &ti;
    check(vkCreateSemaphore(device, &si, nullptr, &timeline), "vkCreateSemaphore");
  }

  void make_frame_buffer(VkDeviceSize bytes) {
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = bytes;
    bi.usage = VK_BUFFER_USAGE_TRANSFER_SRC_BIT;  // the engine copies frames out of it
    check(vkCreateBuffer(device, &bi, nullptr, &buffer), "vkCreateBuffer");
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, buffer, &req);
    VkPhysicalDeviceMemoryProperties mp;
    vkGetPhysicalDeviceMemoryProperties(physical, &mp);
    const VkMemoryPropertyFlags want =
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    ai.memoryTypeIndex = mp.memoryTypeCount;
    for (uint32_t t = 0; t < mp.memoryTypeCount && ai.memoryTypeIndex == mp.memoryTypeCount; ++t)
      if ((req.memoryTypeBits & (1u << t)) && (mp.memoryTypes[t].propertyFlags & want) == want)
        ai.memoryTypeIndex = t;
    if (ai.memoryTypeIndex == mp.memoryTypeCount) throw std::runtime_error("no host-visible memory");
    check(vkAllocateMemory(device, &ai, nullptr, &memory), "vkAllocateMemory");
    check(vkBindBufferMemory(device, buffer, memory, 0), "vkBindBufferMemory");
    check(vkMapMemory(device, memory, 0, VK_WHOLE_SIZE, 0, &mapped), "vkMapMemory");
  }

  uniplane::AppDevice handles() const {
    uniplane::AppDevice d;
    d.instance = instance;
    d.physical_device = physical;
    d.device = device;
    d.queue_family = family;
    d.queue_index = 0;
    d.device_extensions = requirements->extension_names();
    d.enabled_features = requirements->features();
    return d;
  }

  ~App() {
    if (device) vkDeviceWaitIdle(device);
    if (mapped) vkUnmapMemory(device, memory);
    if (buffer) vkDestroyBuffer(device, buffer, nullptr);
    if (memory) vkFreeMemory(device, memory, nullptr);
    if (timeline) vkDestroySemaphore(device, timeline, nullptr);
    if (device) vkDestroyDevice(device, nullptr);
    if (instance) vkDestroyInstance(instance, nullptr);
  }
};

int run(int argc, char** argv) {
  if (argc < 2) {
    std::cerr << "usage: stream_scene SCENE_DIR [--weights FILE] [--max-frames N]\n";
    return 2;
  }
  uniplane::ReconstructorOptions options;
  size_t max_frames = 0;
  for (int i = 2; i + 1 < argc; i += 2) {
    if (std::string(argv[i]) == "--weights")
      options.weights = argv[i + 1];
    else if (std::string(argv[i]) == "--max-frames")
      max_frames = std::stoul(argv[i + 1]);
    else
      throw std::runtime_error(std::string("unknown option ") + argv[i]);
  }
  const SceneFiles scene = list_scene(argv[1]);
  const size_t count = max_frames > 0 ? std::min(max_frames, scene.frames.size()) : scene.frames.size();
  if (!scene.seven_scenes) {  // a synth scene's world is z-up with the floor at z = 0
    options.world.up = uniplane::Vector3{0, 0, 1};
    options.world.floor = uniplane::WorldFrame::Floor::given;
  }
  options.on_fragment = [](const uniplane::FragmentReport& r) {
    std::printf(
        "fragment %d: %zu views, %lld voxels, %lld planes found (%lld tracked), %.0f ms; map %zu planes\n",
        r.fragment, r.keyframes.size(), (long long)r.voxels, (long long)r.planes_found,
        (long long)r.planes_tracked, r.ms, r.map->size());
  };

  App app;
  uniplane::Reconstructor rec(app.handles(), options);
  std::printf("weights: %s\n", rec.weights().c_str());

  uint64_t value = 0;  // the app's timeline: odd = frame written, even = the engine is done with it
  for (size_t i = 0; i < count; ++i) {
    const SceneFrame& f = scene.frames[i];
    cv::Mat bgr = cv::imread(f.color.string(), cv::IMREAD_COLOR);
    if (bgr.empty()) throw std::runtime_error("cannot decode " + f.color.string());
    const size_t row_bytes = size_t(bgr.cols) * 3;
    if (!app.buffer) app.make_frame_buffer(row_bytes * size_t(bgr.rows));
    for (int y = 0; y < bgr.rows; ++y)
      std::memcpy(static_cast<char*>(app.mapped) + size_t(y) * row_bytes, bgr.ptr(y), row_bytes);
    VkSemaphoreSignalInfo written{VK_STRUCTURE_TYPE_SEMAPHORE_SIGNAL_INFO};
    written.semaphore = app.timeline;
    written.value = ++value;
    check(vkSignalSemaphore(app.device, &written), "vkSignalSemaphore");

    uniplane::Frame frame;
    frame.buffer = {app.buffer, 0, bgr.cols, bgr.rows, row_bytes, uniplane::PixelFormat::bgr8};
    const std::vector<double> pose = read_numbers(f.pose);
    if (pose.size() != 16) throw std::runtime_error(f.pose.string() + " must hold a 4x4 matrix");
    std::copy(pose.begin(), pose.end(), frame.camera_to_world.begin());
    frame.K = scene.K;
    cv::Mat depth_m;
    if (!f.depth.empty()) {  // 7-Scenes: 16-bit millimetres, 65535 = none
      const cv::Mat mm = cv::imread(f.depth.string(), cv::IMREAD_ANYDEPTH);
      if (!mm.empty()) {
        mm.convertTo(depth_m, CV_32F, 0.001);
        depth_m.setTo(0, mm == 65535);
        frame.depth = uniplane::HostDepth{depth_m.ptr<float>(), depth_m.cols, depth_m.rows, 0, scene.K};
      }
    }
    const uint64_t done = ++value;
    rec.add_frame(frame, {{{app.timeline, done - 1}}, {{app.timeline, done}}});
    // Before the next frame overwrites the buffer: the engine's copy of this one has completed.
    VkSemaphoreWaitInfo wi{VK_STRUCTURE_TYPE_SEMAPHORE_WAIT_INFO};
    wi.semaphoreCount = 1;
    wi.pSemaphores = &app.timeline;
    wi.pValues = &done;
    check(vkWaitSemaphores(app.device, &wi, UINT64_MAX), "vkWaitSemaphores");
  }
  rec.finish();

  const std::vector<uniplane::Plane> planes = rec.planes();
  std::printf("%zu frames, %zu keyframes, %zu fragments, %zu planes (scene's world frame):\n", rec.frames(),
              rec.keyframes(), rec.fragments(), planes.size());
  for (const uniplane::Plane& p : planes)
    std::printf(
        "  plane %d: normal (%.3f, %.3f, %.3f), offset %.3f m, area %.2f m², centroid (%.2f, %.2f, %.2f)\n",
        p.id, p.normal[0], p.normal[1], p.normal[2], p.offset, p.area_m2, p.centroid[0], p.centroid[1],
        p.centroid[2]);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const uniplane::Error& e) {
    std::cerr << "uniplane error: " << e.what() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << "\n";
  }
  return 1;
}
