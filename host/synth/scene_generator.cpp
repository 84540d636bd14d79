#include "host/synth/scene_generator.h"

#include <algorithm>
#include <cmath>

#include "engine/util/error.h"
#include "host/synth/generator_parts.h"
#include "host/synth/textures.h"

namespace uniplane::host::synth {

bool WallInfo::span_free(const WallSpan& s, double gap) const {
  if (s.a0 < gap || s.a1 > length - gap) return false;
  for (const auto& u : used)
    if (s.a0 < u.a1 + gap && u.a0 < s.a1 + gap && s.z0 < u.z1 + gap && u.z0 < s.z1 + gap) return false;
  return true;
}

int Builder::add_texture(TextureFamily family, const Eigen::Vector3d& base) {
  Rng texture_rng(rng.next());
  scene.textures.push_back(procedural_texture(family, base, texture_rng, options.texture_size));
  return int(scene.textures.size()) - 1;
}

int Builder::add_texture_or_photo(double p, TextureFamily fallback, const Eigen::Vector3d& base,
                                  double metres) {
  if (!options.photos.empty() && rng.chance(p)) {
    const std::string& path = options.photos[size_t(rng.integer(0, int(options.photos.size()) - 1))];
    if (auto tex = photo_texture(path, metres, options.texture_size)) {
      scene.textures.push_back(std::move(*tex));
      return int(scene.textures.size()) - 1;
    }
  }
  return add_texture(fallback, base);
}

void Builder::add(SynthPlane plane, int texture) {
  plane.texture = texture;
  const auto& tex = scene.textures[size_t(texture)];
  plane.texture_offset = {rng.uniform(0, tex.metres_per_repeat.x()),
                          rng.uniform(0, tex.metres_per_repeat.y())};
  scene.planes.push_back(std::move(plane));
}

namespace {

void add_lights(Builder& b) {
  SynthScene& s = b.scene;
  const Eigen::Vector2d lo = s.footprint_min(), hi = s.footprint_max();
  const double area = (hi - lo).prod();
  const int count = b.rng.integer(1, area > 25 ? 3 : 2);
  for (int i = 0; i < count; ++i) {
    Eigen::Vector2d p;
    for (int tries = 0; tries < 200; ++tries) {
      p = {b.rng.uniform(lo.x(), hi.x()), b.rng.uniform(lo.y(), hi.y())};
      if (s.inside_footprint(p, 0.6)) break;
    }
    PointLight light;
    light.position = {p.x(), p.y(), s.height - b.rng.uniform(0.2, 0.5)};
    const double warm = b.rng.uniform(-1, 1);
    light.color = Eigen::Vector3f(float(1 + 0.06 * warm), 1.0f, float(1 - 0.12 * warm));
    light.intensity = b.rng.uniform(2.0, 3.5) * std::sqrt(area / 20.0) / std::sqrt(double(count));
    s.lights.push_back(light);
  }
  s.ambient = b.rng.uniform(0.15, 0.3);
}

void check_scene(const SynthScene& s, const SceneOptions& o) {
  const int n = int(s.planes.size());
  if (n < o.min_planes || n > o.max_planes)
    throw Error("synth: scene " + std::to_string(s.seed) + " has " + std::to_string(n) +
                " planes, outside the requested " + std::to_string(o.min_planes) + ".." +
                std::to_string(o.max_planes));
  for (const auto& p : s.planes) {
    if (p.pieces.empty()) throw Error("synth: plane '" + p.label + "' has no pieces");
    for (const auto& piece : p.pieces)
      if (piece.size() < 3 || piece.size() > size_t(kMaxPieceEdges))
        throw Error("synth: plane '" + p.label + "' has a piece with " + std::to_string(piece.size()) +
                    " edges");
    if (!(p.area() > 0))
      throw Error("synth: plane '" + p.label + "' has no area (pieces not counter-clockwise?)");
  }
}

}  // namespace

SynthScene generate_scene(uint64_t seed, const SceneOptions& options) {
  if (options.min_planes < 10 || options.max_planes < options.min_planes)
    throw Error("synth: plane count range must be at least 10 and non-empty");
  SynthScene scene;
  scene.seed = seed;
  Rng rng(derive_seed(seed, 1));
  Builder b{scene, rng, options, {}, {}, {}};
  build_room_shell(b);
  const int lo = std::max(options.min_planes, b.plane_count());
  const int target = rng.integer(std::min(lo + 4, options.max_planes), options.max_planes);
  build_furniture(b, target);
  // Floor and ceiling go last among the planes' construction but first in the id order.
  scene.planes.insert(scene.planes.begin(), {std::move(b.floor), std::move(b.ceiling)});
  for (size_t i = 0; i < scene.planes.size(); ++i) scene.planes[i].id = int(i);
  add_lights(b);
  check_scene(scene, options);
  return scene;
}

}  // namespace uniplane::host::synth
