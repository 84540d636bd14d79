#include "host/export/glb_writer.h"

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstring>
#include <limits>

#include "engine/util/error.h"
#include "host/export/gltf.h"
#include "host/planes/polygon_triangulation.h"
#include "host/util/atomic_file.h"

namespace uniplane::host {

namespace {

// Appends raw bytes to the single buffer as a new, 4-byte aligned buffer view; returns its index.
int add_view(tinygltf::Model& m, const void* data, size_t bytes, int target) {
  auto& buf = m.buffers[0].data;
  while (buf.size() % 4) buf.push_back(0);
  tinygltf::BufferView view;
  view.buffer = 0;
  view.byteOffset = buf.size();
  view.byteLength = bytes;
  view.target = target;  // 0: not a vertex/index buffer (an image)
  const auto* p = static_cast<const unsigned char*>(data);
  buf.insert(buf.end(), p, p + bytes);
  m.bufferViews.push_back(view);
  return int(m.bufferViews.size()) - 1;
}

int add_accessor(tinygltf::Model& m, int view, int component, int type, size_t count,
                 std::vector<double> min = {}, std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.type = type;
  a.count = count;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  m.accessors.push_back(a);
  return int(m.accessors.size()) - 1;
}

// glTF colour factors are linear; instance colours are sRGB bytes.
double srgb_to_linear(uint8_t c) {
  const double s = c / 255.0;
  return s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
}

int add_texture(tinygltf::Model& m, const PlaneTexture& tex, const std::string& name) {
  // PNG through OpenCV (BGR order in, so swap); the bytes live in the binary chunk.
  cv::Mat rgb(tex.image.height, tex.image.width, CV_8UC3, const_cast<uint8_t*>(tex.image.rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(rgb, bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> png;
  if (!cv::imencode(".png", bgr, png)) throw Error(name + ": PNG encoding of the texture failed");
  tinygltf::Image image;
  image.name = name;
  image.mimeType = "image/png";
  image.bufferView = add_view(m, png.data(), png.size(), 0);
  image.width = tex.image.width;
  image.height = tex.image.height;
  m.images.push_back(image);
  tinygltf::Texture t;
  t.sampler = 0;
  t.source = int(m.images.size()) - 1;
  m.textures.push_back(t);
  return int(m.textures.size()) - 1;
}

void add_plane(tinygltf::Model& m, const Plane& p, std::vector<int>& root_children) {
  const std::string name = "plane_" + std::to_string(p.id);
  if (p.faces.empty()) throw Error(name + ": the plane has no triangles to export");
  const size_t nv = p.vertices.size();

  std::vector<float> positions(nv * 3), normals(nv * 3);
  std::vector<double> lo(3, std::numeric_limits<double>::infinity()),
      hi(3, -std::numeric_limits<double>::infinity());
  for (size_t i = 0; i < nv; ++i)
    for (int k = 0; k < 3; ++k) {
      positions[i * 3 + k] = float(p.vertices[i][k]);
      normals[i * 3 + k] = float(p.normal[k]);
      lo[k] = std::min(lo[k], double(positions[i * 3 + k]));  // bounds of the stored floats
      hi[k] = std::max(hi[k], double(positions[i * 3 + k]));
    }
  std::vector<uint32_t> indices;
  indices.reserve(p.faces.size() * 3);
  for (const auto& f : p.faces)
    for (int k = 0; k < 3; ++k) indices.push_back(uint32_t(f[k]));

  tinygltf::Primitive prim;
  prim.mode = TINYGLTF_MODE_TRIANGLES;
  prim.attributes["POSITION"] =
      add_accessor(m, add_view(m, positions.data(), positions.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv, lo, hi);
  prim.attributes["NORMAL"] =
      add_accessor(m, add_view(m, normals.data(), normals.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC3, nv);
  prim.indices =
      add_accessor(m, add_view(m, indices.data(), indices.size() * 4, TINYGLTF_TARGET_ELEMENT_ARRAY_BUFFER),
                   TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, TINYGLTF_TYPE_SCALAR, indices.size());

  tinygltf::Material mat;
  mat.name = name;
  mat.doubleSided = true;  // planes are seen from both sides
  mat.pbrMetallicRoughness.metallicFactor = 0.0;
  mat.pbrMetallicRoughness.roughnessFactor = 1.0;
  if (p.texture) {
    std::vector<float> uv;
    uv.reserve(nv * 2);
    for (const auto& t : p.texture->uv) uv.push_back(t.x()), uv.push_back(t.y());
    prim.attributes["TEXCOORD_0"] =
        add_accessor(m, add_view(m, uv.data(), uv.size() * 4, TINYGLTF_TARGET_ARRAY_BUFFER),
                     TINYGLTF_COMPONENT_TYPE_FLOAT, TINYGLTF_TYPE_VEC2, nv);
    mat.pbrMetallicRoughness.baseColorTexture.index = add_texture(m, *p.texture, name);
    mat.pbrMetallicRoughness.baseColorFactor = {1.0, 1.0, 1.0, 1.0};
  } else {
    mat.pbrMetallicRoughness.baseColorFactor = {srgb_to_linear(p.color[0]), srgb_to_linear(p.color[1]),
                                                srgb_to_linear(p.color[2]), 1.0};
  }
  m.materials.push_back(mat);
  prim.material = int(m.materials.size()) - 1;

  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(prim);
  m.meshes.push_back(mesh);

  tinygltf::Node node;
  node.name = name;
  node.mesh = int(m.meshes.size()) - 1;
  tinygltf::Value::Object extras;
  extras["plane_id"] = tinygltf::Value(p.id);
  extras["normal"] = tinygltf::Value(tinygltf::Value::Array{
      tinygltf::Value(p.normal.x()), tinygltf::Value(p.normal.y()), tinygltf::Value(p.normal.z())});
  extras["offset"] = tinygltf::Value(p.offset);
  extras["score"] = tinygltf::Value(p.score);
  node.extras = tinygltf::Value(std::move(extras));
  m.nodes.push_back(node);
  root_children.push_back(int(m.nodes.size()) - 1);
}

}  // namespace

void write_glb(const std::string& path, const PlaneSet& input) {
  PlaneSet set = input;
  for (auto& p : set.planes) {
    if (p.faces.empty() && p.polygons.empty())
      throw Error(path + ": plane " + std::to_string(p.id) + " has neither a mesh nor polygons");
    if (p.faces.empty() && p.texture)
      throw Error(path + ": plane " + std::to_string(p.id) + " has a texture but no mesh for its UVs");
    mesh_from_polygons(p);
  }
  validate_plane_set(set, path);

  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "uniplane";
  m.buffers.resize(1);
  tinygltf::Sampler sampler;
  sampler.magFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.minFilter = TINYGLTF_TEXTURE_FILTER_LINEAR;
  sampler.wrapS = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  sampler.wrapT = TINYGLTF_TEXTURE_WRAP_CLAMP_TO_EDGE;
  m.samplers.push_back(sampler);

  tinygltf::Node root;
  root.name = "world";
  // -90° about x maps world (x, y, z) to glTF (x, z, -y): z up becomes y up.
  root.rotation = {-std::sqrt(0.5), 0.0, 0.0, std::sqrt(0.5)};
  m.nodes.push_back(root);
  std::vector<int> children;
  for (const auto& p : set.planes) add_plane(m, p, children);
  m.nodes[0].children = children;
  while (m.buffers[0].data.size() % 4) m.buffers[0].data.push_back(0);
  if (m.textures.empty()) m.samplers.clear();
  if (m.buffers[0].data.empty()) m.buffers.clear();  // a glTF buffer may not be empty

  tinygltf::Scene scene;
  scene.name = "planes";
  scene.nodes = {0};
  m.scenes.push_back(scene);
  m.defaultScene = 0;

  write_file_atomically(
      path,
      [&](std::ostream& out) {
        tinygltf::TinyGLTF writer;
        if (!writer.WriteGltfSceneToStream(&m, out, false, true))
          throw Error(path + ": tinygltf failed to serialise the model");
      },
      true);
}

}  // namespace uniplane::host
