// The library API (include/uniplane/reconstructor.h) on the test harness's adopted device, under the
// validation layer: frames streamed one by one give the planes `uniplane reconstruct` (reconstruct_scene)
// gives on the same video; poses in a rigidly moved world give the same planes moved with it; a frame in
// the app's VkBuffer is read only after the app's timeline value and the reconstructor signals the app's
// semaphore when done; bad frames are clear errors that change nothing; an own device works too.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <chrono>
#include <cstring>
#include <functional>
#include <thread>

#include "host/fragments/fragments.h"
#include "host/io/scene_reader.h"
#include "host/io/world_up.h"
#include "host/pipeline/scene_reconstruction.h"
#include "host/synth/scene_writer.h"
#include "tests/support/temp_dir.h"
#include "tests/support/test_device.h"
#include "uniplane/reconstructor.h"

namespace uniplane {
namespace {

using test::TestDevice;

Matrix4 row_major4(const Eigen::Matrix4d& m) {
  Matrix4 out{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) out[size_t(4 * r + c)] = m(r, c);
  return out;
}
Matrix3 row_major3(const Eigen::Matrix3d& m) {
  Matrix3 out{};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[size_t(3 * r + c)] = m(r, c);
  return out;
}

Eigen::Matrix4d eigen(const Matrix4& m) {
  return Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(m.data());
}

AppDevice app_device() {
  const vk::ExternalDevice e = TestDevice::get().external();
  AppDevice d;
  d.instance = e.instance;
  d.physical_device = e.physical_device;
  d.device = e.device;
  d.queue_family = e.queue_family;
  d.queue_index = e.queue_index;
  d.instance_debug_utils = e.instance_debug_utils;
  d.device_extensions = e.device_extensions;
  d.enabled_features = e.enabled_features;
  return d;
}

// A 64x48 rendered room (the tiny network's input size), read back as the reader delivers it (ScanNet
// layout, z-up: its alignment is the identity).
class ReconstructorTest : public test::VkTest {
 protected:
  static void SetUpTestSuite() {
    dir_ = std::make_unique<test::TempDir>("reconstructor-api");
    host::synth::SynthWriteOptions o;
    o.frames = 90;
    o.width = 64;
    o.height = 48;
    o.render.color_samples = 1;
    o.render.shadows = false;
    o.scene.texture_size = 64;
    scene_dir_ = *dir_ / "scene";
    host::synth::write_synth_scene(TestDevice::get().ctx(), scene_dir_, 11, o);
    scene_ = std::make_unique<host::Scene>(host::read_scene(scene_dir_));
    // Small fragments keep the test fast: 4 keyframes each, a 3.84 x 3.84 x 2.56 m volume at 8 cm.
    fragments_ = pipeline::PipelineConfig::preset("tiny").fragments;
    fragments_.views_per_fragment = 4;
    fragments_.volume_voxels = {48, 48, 32};
    fragments_.voxel_size_m = 0.08;
    fragments_path_ = *dir_ / "fragments.json";
    host::save_fragment_config(fragments_path_, fragments_);
    for (size_t i = 0; i < scene_->size(); ++i) images_.push_back(scene_->load_color(i));
  }
  static void TearDownTestSuite() {
    images_.clear();
    scene_.reset();
    dir_.reset();
  }

  static ReconstructorOptions options() {
    ReconstructorOptions o;
    o.random_weights_preset = "tiny";
    o.seed = 5;
    o.fragment_config = fragments_path_;
    o.world.up = Vector3{0, 0, 1};
    o.world.floor = WorldFrame::Floor::given;
    return o;
  }
  static Frame frame(size_t i, const Eigen::Matrix4d& world_from_scene = Eigen::Matrix4d::Identity()) {
    Frame f;
    f.image.pixels = images_[i].data;
    f.image.width = images_[i].cols;
    f.image.height = images_[i].rows;
    f.camera_to_world = row_major4(world_from_scene * scene_->frames[i].pose);
    f.K = row_major3(scene_->frames[i].K);
    return f;
  }

  static inline std::unique_ptr<test::TempDir> dir_;
  static inline std::string scene_dir_;
  static inline std::unique_ptr<host::Scene> scene_;
  static inline std::vector<cv::Mat> images_;
  static inline host::FragmentConfig fragments_;
  static inline std::string fragments_path_;
};

void expect_same_planes(const std::vector<Plane>& api, const host::PlaneSet& cli, double tol) {
  ASSERT_EQ(api.size(), cli.planes.size());
  for (size_t i = 0; i < api.size(); ++i) {
    const host::Plane& c = cli.planes[i];
    EXPECT_EQ(api[i].id, c.id);
    EXPECT_NEAR(api[i].offset, c.offset, tol);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(api[i].normal[size_t(a)], c.normal[a], tol);
    ASSERT_EQ(api[i].vertices.size(), c.vertices.size());
    for (size_t v = 0; v < c.vertices.size(); ++v)
      for (int a = 0; a < 3; ++a) EXPECT_NEAR(api[i].vertices[v][size_t(a)], c.vertices[v][a], tol);
    EXPECT_EQ(api[i].fragments, c.fragments);
  }
}

TEST_F(ReconstructorTest, StreamingGivesTheReconstructCommandsPlanes) {
  pipeline::ReconstructOptions ro;
  ro.fragments = fragments_;
  ro.max_fragments = 2;
  ro.seed = 5;
  const pipeline::ScenePlan plan = pipeline::plan_reconstruction(scene_dir_, ro);
  ASSERT_GE(plan.plan.fragments.size(), 2u);
  ASSERT_FALSE(plan.plan.fragments[1].partial);
  ASSERT_TRUE(plan.scene.alignment.world_from_input.isIdentity());
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx(), 5);
  const pipeline::SceneReconstruction want = pipeline::reconstruct_scene(ctx(), model, plan, ro);
  ASSERT_FALSE(want.planes.planes.empty()) << "random weights gave no plane; the comparison needs one";

  ReconstructorOptions o = options();
  std::vector<FragmentReport> reports;
  std::vector<size_t> map_sizes;
  o.on_fragment = [&](const FragmentReport& r) {
    reports.push_back(r);
    map_sizes.push_back(r.map->size());
  };
  Reconstructor rec(app_device(), o);
  EXPECT_EQ(rec.network_image_size(), (std::array<int, 2>{64, 48}));
  EXPECT_TRUE(rec.weights().empty());
  const size_t last = plan.plan.fragments[1].frames.back();
  size_t keyframes = 0;
  for (size_t i = 0; i <= last; ++i) keyframes += rec.add_frame(frame(i));
  EXPECT_EQ(keyframes, 8u);
  EXPECT_EQ(rec.keyframes(), 8u);
  EXPECT_EQ(rec.frames(), last + 1);
  ASSERT_EQ(reports.size(), 2u);
  EXPECT_EQ(rec.fragments(), 2u);
  for (size_t f = 0; f < 2; ++f) {
    EXPECT_EQ(reports[f].fragment, int(f));
    EXPECT_EQ(reports[f].keyframes, plan.plan.fragments[f].frames);
    EXPECT_EQ(reports[f].voxels, want.fragments[f].detection.voxels);
    EXPECT_EQ(reports[f].keys, want.fragments[f].detection.keys);
  }
  EXPECT_EQ(map_sizes.back(), want.planes.planes.size());
  expect_same_planes(rec.planes(), want.planes, 1e-9);
  ASSERT_TRUE(rec.engine_from_world().has_value());
  EXPECT_EQ(*rec.engine_from_world(), row_major4(Eigen::Matrix4d::Identity()));
}

TEST_F(ReconstructorTest, PlanesComeBackInTheCallersFrame) {
  // The caller's world: the room tilted 30° (up = R z) and lifted 2 m along up. Given that up and floor
  // height, the engine's frame is the room's again, so the planes are the room's planes moved by T.
  const Eigen::Vector3d up = Eigen::Vector3d(0.4, -0.3, 1.0).normalized();
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T.topLeftCorner<3, 3>() =
      Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up).toRotationMatrix();
  T.topRightCorner<3, 1>() = 2.0 * up;

  pipeline::ReconstructOptions ro;
  ro.fragments = fragments_;
  ro.max_fragments = 1;
  ro.seed = 5;
  const pipeline::ScenePlan plan = pipeline::plan_reconstruction(scene_dir_, ro);
  pipeline::PipelineModel model(pipeline::PipelineConfig::preset("tiny"));
  model.materialize(ctx(), 5);
  host::PlaneSet want = pipeline::reconstruct_scene(ctx(), model, plan, ro).planes;
  ASSERT_FALSE(want.planes.empty());
  for (host::Plane& p : want.planes) {
    for (Eigen::Vector3d& v : p.vertices) v = (T * v.homogeneous()).head<3>();
    const Eigen::Vector3d n = T.topLeftCorner<3, 3>() * p.normal;
    p.offset -= n.dot(T.topRightCorner<3, 1>());
    p.normal = n;
  }

  ReconstructorOptions o = options();
  o.world.up = Vector3{up.x() * 3, up.y() * 3, up.z() * 3};  // any length
  o.world.floor_height_m = 2.0;
  Reconstructor rec(app_device(), o);
  for (size_t i = 0; i <= plan.plan.fragments[0].frames.back(); ++i) rec.add_frame(frame(i, T));
  ASSERT_EQ(rec.fragments(), 1u);
  expect_same_planes(rec.planes(), want, 1e-6);
  const Eigen::Matrix4d engine = eigen(*rec.engine_from_world());
  EXPECT_LT((engine * T - Eigen::Matrix4d::Identity()).cwiseAbs().maxCoeff(), 1e-9);
}

// The app's side of the frame-in-a-VkBuffer test: a host-visible buffer it owns.
struct AppBuffer {
  VkDevice device = VK_NULL_HANDLE;
  VkBuffer buffer = VK_NULL_HANDLE;
  VkDeviceMemory memory = VK_NULL_HANDLE;
  void* mapped = nullptr;
  AppBuffer(VkDeviceSize bytes, VkBufferUsageFlags usage) : device(TestDevice::get().device()) {
    VkBufferCreateInfo bi{VK_STRUCTURE_TYPE_BUFFER_CREATE_INFO};
    bi.size = bytes;
    bi.usage = usage;
    EXPECT_EQ(vkCreateBuffer(device, &bi, nullptr, &buffer), VK_SUCCESS);
    VkMemoryRequirements req;
    vkGetBufferMemoryRequirements(device, buffer, &req);
    VkPhysicalDeviceMemoryProperties mp;
    vkGetPhysicalDeviceMemoryProperties(TestDevice::get().physical(), &mp);
    const VkMemoryPropertyFlags want =
        VK_MEMORY_PROPERTY_HOST_VISIBLE_BIT | VK_MEMORY_PROPERTY_HOST_COHERENT_BIT;
    VkMemoryAllocateInfo ai{VK_STRUCTURE_TYPE_MEMORY_ALLOCATE_INFO};
    ai.allocationSize = req.size;
    for (uint32_t t = 0; t < mp.memoryTypeCount; ++t)
      if ((req.memoryTypeBits & (1u << t)) && (mp.memoryTypes[t].propertyFlags & want) == want) {
        ai.memoryTypeIndex = t;
        break;
      }
    EXPECT_EQ(vkAllocateMemory(device, &ai, nullptr, &memory), VK_SUCCESS);
    EXPECT_EQ(vkBindBufferMemory(device, buffer, memory, 0), VK_SUCCESS);
    EXPECT_EQ(vkMapMemory(device, memory, 0, VK_WHOLE_SIZE, 0, &mapped), VK_SUCCESS);
  }
  ~AppBuffer() {
    vkUnmapMemory(device, memory);
    vkDestroyBuffer(device, buffer, nullptr);
    vkFreeMemory(device, memory, nullptr);
  }
};

// One fragment of two keyframes (frames 0 and `second`), with frame `second` supplied by `second_frame`.
struct TwoViewRun {
  int64_t voxels = -1, keys = -1;
  std::vector<Plane> planes;
};

TEST_F(ReconstructorTest, AdoptedDeviceWaitsForAndSignalsTheAppsTimelineSemaphores) {
  if (!ctx().caps().timeline_semaphore) GTEST_SKIP() << "no timeline semaphores";
  const VkDevice dev = TestDevice::get().device();
  // Two-keyframe fragments, so one fragment runs on the frame the app hands over in its buffer.
  host::FragmentConfig fc = fragments_;
  fc.views_per_fragment = 2;
  const std::string fc_path = *dir_ / "two_views.json";
  host::save_fragment_config(fc_path, fc);
  const std::vector<size_t> keys = host::plan_fragments(host::camera_views(*scene_), fc).keyframes;
  ASSERT_GE(keys.size(), 2u);
  const size_t second = keys[1];
  const cv::Mat& img = images_[second];
  const size_t pitch = 64 * 3 + 16;  // padded rows
  const VkDeviceSize offset = 256;

  auto run = [&](const std::function<void(Reconstructor&)>& add_second) {
    ReconstructorOptions o = options();
    o.fragment_config = fc_path;
    TwoViewRun out;
    o.on_fragment = [&](const FragmentReport& r) { out.voxels = r.voxels, out.keys = r.keys; };
    Reconstructor rec(app_device(), o);
    EXPECT_TRUE(rec.add_frame(frame(0)));
    add_second(rec);
    EXPECT_EQ(rec.fragments(), 1u);
    out.planes = rec.planes();
    return out;
  };
  const TwoViewRun host_run = run([&](Reconstructor& rec) { EXPECT_TRUE(rec.add_frame(frame(second))); });

  VkSemaphoreTypeCreateInfo ti{VK_STRUCTURE_TYPE_SEMAPHORE_TYPE_CREATE_INFO};
  ti.semaphoreType = VK_SEMAPHORE_TYPE_TIMELINE;
  VkSemaphoreCreateInfo si{VK_STRUCTURE_TYPE_SEMAPHORE_CREATE_INFO};
  si.pNext = &ti;
  VkSemaphore sem = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateSemaphore(dev, &si, nullptr, &sem), VK_SUCCESS);
  AppBuffer upload(offset + 48 * pitch, VK_BUFFER_USAGE_TRANSFER_SRC_BIT);
  AppBuffer frame_buffer(offset + 48 * pitch,
                         VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT);
  std::memset(frame_buffer.mapped, 0, size_t(offset + 48 * pitch));
  for (int y = 0; y < 48; ++y)
    std::memcpy(static_cast<uint8_t*>(upload.mapped) + offset + size_t(y) * pitch, img.ptr(y), 64 * 3);

  // The app's GPU work: after value 1 (signalled from the host later), copy the frame into its buffer and
  // signal 2. The reconstructor reads the buffer after 2 and signals 3; the app's next work waits for 3.
  VkCommandPoolCreateInfo pi{VK_STRUCTURE_TYPE_COMMAND_POOL_CREATE_INFO};
  pi.queueFamilyIndex = ctx().queue_family();
  VkCommandPool pool = VK_NULL_HANDLE;
  ASSERT_EQ(vkCreateCommandPool(dev, &pi, nullptr, &pool), VK_SUCCESS);
  VkCommandBufferAllocateInfo ai{VK_STRUCTURE_TYPE_COMMAND_BUFFER_ALLOCATE_INFO};
  ai.commandPool = pool;
  ai.level = VK_COMMAND_BUFFER_LEVEL_PRIMARY;
  ai.commandBufferCount = 2;
  VkCommandBuffer cmds[2];
  ASSERT_EQ(vkAllocateCommandBuffers(dev, &ai, cmds), VK_SUCCESS);
  VkCommandBufferBeginInfo bi{VK_STRUCTURE_TYPE_COMMAND_BUFFER_BEGIN_INFO};
  ASSERT_EQ(vkBeginCommandBuffer(cmds[0], &bi), VK_SUCCESS);
  VkBufferCopy region{0, 0, offset + 48 * pitch};
  vkCmdCopyBuffer(cmds[0], upload.buffer, frame_buffer.buffer, 1, &region);
  ASSERT_EQ(vkEndCommandBuffer(cmds[0]), VK_SUCCESS);
  ASSERT_EQ(vkBeginCommandBuffer(cmds[1], &bi), VK_SUCCESS);
  vkCmdFillBuffer(cmds[1], frame_buffer.buffer, 0, VK_WHOLE_SIZE, 0);  // the app reuses its buffer
  ASSERT_EQ(vkEndCommandBuffer(cmds[1]), VK_SUCCESS);
  auto submit = [&](VkCommandBuffer cmd, uint64_t wait, uint64_t signal) {
    VkTimelineSemaphoreSubmitInfo tsi{VK_STRUCTURE_TYPE_TIMELINE_SEMAPHORE_SUBMIT_INFO};
    tsi.waitSemaphoreValueCount = 1;
    tsi.pWaitSemaphoreValues = &wait;
    tsi.signalSemaphoreValueCount = 1;
    tsi.pSignalSemaphoreValues = &signal;
    const VkPipelineStageFlags stage = VK_PIPELINE_STAGE_TRANSFER_BIT;
    VkSubmitInfo s{VK_STRUCTURE_TYPE_SUBMIT_INFO};
    s.pNext = &tsi;
    s.waitSemaphoreCount = 1;
    s.pWaitSemaphores = &sem;
    s.pWaitDstStageMask = &stage;
    s.commandBufferCount = 1;
    s.pCommandBuffers = &cmd;
    s.signalSemaphoreCount = 1;
    s.pSignalSemaphores = &sem;
    ASSERT_EQ(vkQueueSubmit(ctx().queue(), 1, &s, VK_NULL_HANDLE), VK_SUCCESS);
  };

  double add_seconds = 0;
  const TwoViewRun buffer_run = run([&](Reconstructor& rec) {
    submit(cmds[0], 1, 2);
    std::thread host_signal([&] {
      std::this_thread::sleep_for(std::chrono::milliseconds(300));
      VkSemaphoreSignalInfo sig{VK_STRUCTURE_TYPE_SEMAPHORE_SIGNAL_INFO};
      sig.semaphore = sem;
      sig.value = 1;
      EXPECT_EQ(vkSignalSemaphore(dev, &sig), VK_SUCCESS);
    });
    Frame f = frame(second);
    f.image = {};
    f.buffer = {frame_buffer.buffer, offset, 64, 48, pitch, PixelFormat::rgb8};
    const auto t0 = std::chrono::steady_clock::now();
    EXPECT_TRUE(rec.add_frame(f, {{{sem, 2}}, {{sem, 3}}}));
    add_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    host_signal.join();
    uint64_t value = 0;
    EXPECT_EQ(vkGetSemaphoreCounterValue(dev, sem, &value), VK_SUCCESS);
    EXPECT_EQ(value, 3u) << "signalled when add_frame returns";
    submit(cmds[1], 3, 4);
    const uint64_t four = 4;
    VkSemaphoreWaitInfo wi{VK_STRUCTURE_TYPE_SEMAPHORE_WAIT_INFO};
    wi.semaphoreCount = 1;
    wi.pSemaphores = &sem;
    wi.pValues = &four;
    EXPECT_EQ(vkWaitSemaphores(dev, &wi, UINT64_MAX), VK_SUCCESS);
  });
  EXPECT_GE(add_seconds, 0.29) << "add_frame read the buffer before the app's value";
  EXPECT_EQ(static_cast<const uint8_t*>(frame_buffer.mapped)[offset + 7], 0) << "the app's refill ran";

  // The buffer frame is the host frame: same fragment, same planes. A black frame is not (the check above
  // can tell the two apart).
  EXPECT_GT(host_run.voxels, 0);
  EXPECT_EQ(buffer_run.voxels, host_run.voxels);
  EXPECT_EQ(buffer_run.keys, host_run.keys);
  ASSERT_EQ(buffer_run.planes.size(), host_run.planes.size());
  for (size_t i = 0; i < host_run.planes.size(); ++i) {
    EXPECT_EQ(buffer_run.planes[i].normal, host_run.planes[i].normal);
    EXPECT_EQ(buffer_run.planes[i].offset, host_run.planes[i].offset);
  }
  const cv::Mat black = cv::Mat::zeros(48, 64, CV_8UC3);
  const TwoViewRun black_run = run([&](Reconstructor& rec) {
    Frame f = frame(second);
    f.image.pixels = black.data;
    rec.add_frame(f);
  });
  EXPECT_TRUE(black_run.voxels != host_run.voxels || black_run.keys != host_run.keys ||
              black_run.planes.size() != host_run.planes.size() ||
              (!host_run.planes.empty() && black_run.planes[0].offset != host_run.planes[0].offset));

  vkDestroyCommandPool(dev, pool, nullptr);
  vkDestroySemaphore(dev, sem, nullptr);
}

void expect_error(const std::function<void()>& f, const std::string& part) {
  try {
    f();
    ADD_FAILURE() << "expected an Error containing \"" << part << "\"";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

TEST_F(ReconstructorTest, BadFramesAreClearErrorsThatChangeNothing) {
  Reconstructor rec(app_device(), options());
  rec.add_frame(frame(0));
  Frame nan = frame(1);
  nan.camera_to_world[3] = std::nan("");
  expect_error([&] { rec.add_frame(nan); }, "frame 1: pose entry (0,3) is nan; a pose must be finite");
  Frame scaled = frame(1);
  for (int i : {0, 5, 10}) scaled.camera_to_world[size_t(i)] *= 2;
  expect_error([&] { rec.add_frame(scaled); }, "frame 1: the rotation (upper-left 3x3) is not orthonormal");
  Frame badk = frame(1);
  badk.K[0] = -1;
  expect_error([&] { rec.add_frame(badk); }, "frame 1: intrinsics need fx > 0 and fy > 0");
  const cv::Mat small = cv::Mat::zeros(24, 32, CV_8UC3);
  Frame resized = frame(1);
  resized.image = {small.data, 32, 24, 0, PixelFormat::rgb8};
  expect_error([&] { rec.add_frame(resized); }, "frame 1: the image is 32x24, the first frame's was 64x48");
  Frame none = frame(1);
  none.image.pixels = nullptr;
  expect_error([&] { rec.add_frame(none); }, "frame 1: set exactly one of Frame::image");
  Frame pitch = frame(1);
  pitch.image.row_bytes = 10;
  expect_error([&] { rec.add_frame(pitch); }, "frame 1: row_bytes 10 is less than a row");
  Frame depth = frame(1);
  depth.depth = HostDepth{};
  expect_error([&] { rec.add_frame(depth); }, "frame 1: depth is given but its pointer is null");
  expect_error([&] { rec.add_frame(frame(1), {{{VK_NULL_HANDLE, 1}}, {}}); }, "GpuSync: a null VkSemaphore");
  EXPECT_EQ(rec.frames(), 1u);  // none of them counted
  EXPECT_EQ(rec.keyframes(), 1u);
  rec.add_frame(frame(1));
  EXPECT_EQ(rec.frames(), 2u);

  ReconstructorOptions bad = options();
  bad.world.up = Vector3{0, 0, 0};
  expect_error([&] { Reconstructor r(app_device(), bad); }, "WorldFrame::up must be finite and non-zero");
  bad = options();
  bad.random_weights_preset = "";
  bad.weights = *dir_ / "missing.safetensors";
  expect_error([&] { Reconstructor r(app_device(), bad); }, "missing.safetensors");
}

TEST_F(ReconstructorTest, OwnDeviceAndTheEstimatedAlignment) {
  ReconstructorOptions o = options();
  o.world = {};  // up from the cameras, floor from the camera height
  Reconstructor rec(o);
  Frame buffer_frame = frame(0);
  buffer_frame.image = {};
  buffer_frame.buffer = {reinterpret_cast<VkBuffer>(uintptr_t(1)), 0, 64, 48, 0, PixelFormat::rgb8};
  expect_error([&] { rec.add_frame(buffer_frame); }, "a VkBuffer frame needs the app's device");
  for (size_t i = 0; i < 12; ++i) rec.add_frame(frame(i));
  EXPECT_FALSE(rec.engine_from_world().has_value()) << "fixed with the first fragment";
  rec.finish();
  ASSERT_TRUE(rec.engine_from_world().has_value());
  const Eigen::Matrix4d e = eigen(*rec.engine_from_world());
  // The rotation takes the cameras' up estimate of the 12 frames to +z (the synthetic room is z-up; so
  // few frames leave it some degrees off), and the median camera ends up 1.5 m above the floor.
  std::vector<Eigen::Matrix4d> poses;
  for (size_t i = 0; i < 12; ++i) poses.push_back(scene_->frames[i].pose);
  const Eigen::Vector3d up = host::estimate_up_from_cameras(poses).up;
  EXPECT_LT((e.topLeftCorner<3, 3>() * up - Eigen::Vector3d::UnitZ()).norm(), 1e-9);
  EXPECT_GT(e(2, 2), std::cos(20 * M_PI / 180));
  std::vector<double> z;
  for (size_t i = 0; i < 12; ++i) z.push_back((e * scene_->frames[i].pose)(2, 3));
  std::nth_element(z.begin(), z.begin() + 6, z.end());
  EXPECT_NEAR(z[6], 1.5, 1e-9);
}

}  // namespace
}  // namespace uniplane
