#include "tests/support/raster_scenes.h"

#include <cmath>
#include <iterator>

#include "engine/nn/rng.h"

namespace uniplane::test {

namespace {

struct V3 {
  double x, y, z;
};
V3 operator*(double s, V3 a) {
  return {s * a.x, s * a.y, s * a.z};
}
V3 operator+(V3 a, V3 b) {
  return {a.x + b.x, a.y + b.y, a.z + b.z};
}
double dot(V3 a, V3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
V3 cross(V3 a, V3 b) {
  return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x};
}
V3 unit(V3 a) {
  return (1.0 / std::sqrt(dot(a, a))) * a;
}

void push3(std::vector<float>& v, V3 a) {
  v.insert(v.end(), {float(a.x), float(a.y), float(a.z)});
}

std::vector<double> widen(const std::vector<float>& v) {
  return {v.begin(), v.end()};
}

}  // namespace

const RasterParam kRasterParams[6] = {
    {"normals", &ref::RasterScene::normals, &ops::RasterPlanes::normals, &ops::PlaneRasterGrads::dnormals},
    {"offsets", &ref::RasterScene::offsets, &ops::RasterPlanes::offsets, &ops::PlaneRasterGrads::doffsets},
    {"centres", &ref::RasterScene::centres, &ops::RasterPlanes::centres, &ops::PlaneRasterGrads::dcentres},
    {"axes", &ref::RasterScene::axes, &ops::RasterPlanes::axes, &ops::PlaneRasterGrads::daxes},
    {"radii", &ref::RasterScene::radii, &ops::RasterPlanes::radii, &ops::PlaneRasterGrads::dradii},
    {"colours", &ref::RasterScene::colours, &ops::RasterPlanes::colours, &ops::PlaneRasterGrads::dcolours},
};

std::vector<std::vector<float>> RasterSceneValues::tensors() const {
  std::vector<std::vector<float>> t{intrinsics, poses, normals, offsets, centres, axes, radii, colours};
  if (s.tex_r > 1) t.push_back(texture_radius);
  return t;
}

ref::RasterScene RasterSceneValues::reference() const {
  std::vector<std::vector<double>> t;
  for (const auto& v : tensors()) t.push_back(widen(v));
  return raster_reference(s, options, t);
}

std::vector<std::pair<std::string, Shape>> raster_tensor_shapes(const RasterSceneShape& s) {
  const Shape colours = s.textured() ? Shape{s.planes, s.tex_t, s.tex_r, 3} : Shape{s.planes, 3};
  std::vector<std::pair<std::string, Shape>> out{
      {"intrinsics", {s.views, 4}},  {"cam_to_world", {s.views, 4, 4}},
      {"normals", {s.planes, 3}},    {"offsets", {s.planes}},
      {"centres", {s.planes, 3}},    {"axes", {s.planes, 3}},
      {"radii", {s.planes, s.bins}}, {"colours", colours}};
  if (s.tex_r > 1) out.push_back({"texture_radius", {s.planes}});
  return out;
}

ref::RasterScene raster_reference(const RasterSceneShape& s, const ops::PlaneRasterOptions& options,
                                  const std::vector<std::vector<double>>& tensors) {
  ref::RasterScene r;
  r.views = s.views, r.height = s.height, r.width = s.width, r.planes = s.planes, r.bins = s.bins;
  r.intrinsics = tensors[0], r.poses = tensors[1];
  for (size_t k = 0; k < std::size(kRasterParams); ++k) r.*kRasterParams[k].ref = tensors[2 + k];
  r.tex_t = s.tex_t, r.tex_r = s.tex_r;
  if (s.tex_r > 1) r.texture_radius = tensors[8];
  r.tau = options.tau, r.near = options.near, r.parallel_eps = options.parallel_eps;
  r.depth_softness = options.depth_softness;
  for (int j = 0; j < 3; ++j) r.background[size_t(j)] = options.background[size_t(j)];
  return r;
}

std::vector<RasterSceneSpec> raster_crossing_scenes() {
  return {{{3, 23, 17, 5, 8}, 71}, {{1, 23, 37, 6, 6, 5, 3}, 72}, {{1, 17, 29, 17, 12}, 73}};
}

RasterDeviceScene raster_device_scene(const RasterSceneShape& s, const std::vector<Tensor>& t) {
  return {{t[0], t[1], s.height, s.width},
          {t[2], t[3], t[4], t[5], t[6], t[7], s.tex_r > 1 ? t[8] : Tensor()}};
}

RasterSceneValues make_raster_scene(const RasterSceneShape& s, uint64_t seed, float tau) {
  nn::Rng rng(seed);
  RasterSceneValues sc;
  sc.s = s;
  sc.options.tau = tau;
  sc.options.background = {0.2f, 0.3f, 0.4f};
  for (int64_t v = 0; v < s.views; ++v) {
    const double f = 0.9 * double(s.width);
    sc.intrinsics.insert(sc.intrinsics.end(),
                         {float(f * rng.uniform(0.95, 1.05)), float(f * rng.uniform(0.95, 1.05)),
                          float(0.5 * double(s.width - 1) + 0.3), float(0.5 * double(s.height - 1) - 0.2)});
    const double yaw = rng.uniform(-0.15, 0.15), pitch = rng.uniform(-0.08, 0.08);
    const double cy = std::cos(yaw), sy = std::sin(yaw), cp = std::cos(pitch), sp = std::sin(pitch);
    // R = Ry(yaw) · Rx(pitch)
    const double r[9] = {cy, sy * sp, sy * cp, 0, cp, -sp, -sy, cy * sp, cy * cp};
    const V3 t{0.25 * double(v) - 0.25, rng.uniform(-0.1, 0.1), rng.uniform(-0.2, 0.2)};
    sc.poses.insert(sc.poses.end(),
                    {float(r[0]), float(r[1]), float(r[2]), float(t.x), float(r[3]), float(r[4]), float(r[5]),
                     float(t.y), float(r[6]), float(r[7]), float(r[8]), float(t.z), 0, 0, 0, 1});
  }
  for (int64_t i = 0; i < s.planes; ++i) {
    V3 n, c;
    double base;
    if (i == 0) {
      n = unit({rng.uniform(-0.1, 0.1), rng.uniform(-0.1, 0.1), -1});
      c = {rng.uniform(-0.3, 0.3), rng.uniform(-0.3, 0.3), 4.0};
      base = 1.3;
    } else if (i == 1) {
      n = unit({0, -1, 0.05});
      c = {0, 0.6, 3.0};
      base = 1.6;
    } else if (i == 2) {
      n = {0, 0, 1};
      c = {0, 0, -2};
      base = 1.0;
    } else {
      n = unit({rng.uniform(-0.6, 0.6), rng.uniform(-0.6, 0.6), -1});
      c = {rng.uniform(-1, 1), rng.uniform(-0.6, 0.6), rng.uniform(2, 3.8)};
      base = rng.uniform(0.2, 0.6);
    }
    const V3 on_plane = c;
    if (i >= 3) c = c + rng.uniform(-0.05, 0.05) * n;
    const V3 u = unit(cross(n, unit({rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)})));
    push3(sc.normals, n);
    sc.offsets.push_back(float(-dot(n, on_plane)));
    push3(sc.centres, c);
    push3(sc.axes, u);
    for (int64_t k = 0; k < s.bins; ++k) sc.radii.push_back(float(base * rng.uniform(0.75, 1.25)));
    for (int64_t t = 0; t < s.tex_t * s.tex_r; ++t)
      push3(sc.colours, {rng.uniform(0, 1), rng.uniform(0, 1), rng.uniform(0, 1)});
    // The texture ends inside the boundary's largest radius, so some hits see the clamped last ring.
    sc.texture_radius.push_back(float(base * rng.uniform(0.8, 1.1)));
  }
  return sc;
}

RasterDeviceScene upload_raster_scene(vk::Context& ctx, const RasterSceneValues& sc) {
  const auto shapes = raster_tensor_shapes(sc.s);
  const auto values = sc.tensors();
  std::vector<Tensor> t;
  for (size_t i = 0; i < shapes.size(); ++i)
    t.push_back(Tensor::from(ctx, shapes[i].second, values[i], shapes[i].first));
  return raster_device_scene(sc.s, t);
}

}  // namespace uniplane::test
