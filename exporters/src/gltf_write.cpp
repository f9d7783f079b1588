// SPDX-License-Identifier: GPL-3.0-or-later
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "serpentine/exporters/gltf.h"

namespace serpentine {
namespace {

constexpr int kArrayBuffer = 34962, kElementArrayBuffer = 34963;

/// Appends packed little-endian data to the single buffer and returns a new buffer view.
class BufferBuilder {
 public:
  explicit BufferBuilder(tinygltf::Model& m) : m_(m) {
    if (m_.buffers.empty()) m_.buffers.emplace_back();
  }
  int view(const void* data, std::size_t bytes, int target) {
    auto& buf = m_.buffers[0].data;
    while (buf.size() % 4) buf.push_back(0);
    tinygltf::BufferView v;
    v.buffer = 0;
    v.byteOffset = buf.size();
    v.byteLength = bytes;
    v.target = target;
    const auto* p = static_cast<const unsigned char*>(data);
    buf.insert(buf.end(), p, p + bytes);
    m_.bufferViews.push_back(v);
    return int(m_.bufferViews.size()) - 1;
  }

 private:
  tinygltf::Model& m_;
};

int add_accessor(tinygltf::Model& m, int view, int component, std::size_t count, int type,
                 std::vector<double> min = {}, std::vector<double> max = {}) {
  tinygltf::Accessor a;
  a.bufferView = view;
  a.componentType = component;
  a.count = count;
  a.type = type;
  a.minValues = std::move(min);
  a.maxValues = std::move(max);
  m.accessors.push_back(a);
  return int(m.accessors.size()) - 1;
}

/// VEC3 float accessor of points scaled by `scale`, with exact float min/max when `bounds`.
int vec3_accessor(tinygltf::Model& m, BufferBuilder& b, const std::vector<Vec3>& pts, double scale,
                  bool bounds, bool unit) {
  std::vector<float> f;
  f.reserve(pts.size() * 3);
  for (const Vec3& p : pts) {
    const Vec3 q = unit ? Vec3(p.normalized()) : Vec3(p * scale);
    f.insert(f.end(), {float(q.x()), float(q.y()), float(q.z())});
  }
  std::vector<double> lo, hi;
  if (bounds) {
    lo.assign(3, 1e300), hi.assign(3, -1e300);
    for (std::size_t i = 0; i < f.size(); ++i)
      lo[i % 3] = std::min(lo[i % 3], double(f[i])), hi[i % 3] = std::max(hi[i % 3], double(f[i]));
  }
  const int view = b.view(f.data(), f.size() * sizeof(float), kArrayBuffer);
  return add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, pts.size(), TINYGLTF_TYPE_VEC3, lo, hi);
}

int material_index(tinygltf::Model& m, std::map<std::string, int>& by_name, const Material& mat) {
  const auto it = by_name.find(mat.name);
  if (it != by_name.end()) return it->second;
  tinygltf::Material g;
  g.name = mat.name;
  g.pbrMetallicRoughness.baseColorFactor = {mat.base_color.r, mat.base_color.g, mat.base_color.b,
                                            mat.base_color.a};
  if (mat.base_color.a < 1) g.alphaMode = "BLEND";  // seen through in Blender and other viewers
  g.pbrMetallicRoughness.metallicFactor = mat.metallic;
  g.pbrMetallicRoughness.roughnessFactor = mat.roughness;
  m.materials.push_back(g);
  return by_name[mat.name] = int(m.materials.size()) - 1;
}

int add_mesh_node(tinygltf::Model& m, const std::string& name, tinygltf::Primitive prim) {
  tinygltf::Mesh mesh;
  mesh.name = name;
  mesh.primitives.push_back(std::move(prim));
  m.meshes.push_back(mesh);
  tinygltf::Node node;
  node.name = name;
  node.mesh = int(m.meshes.size()) - 1;
  m.nodes.push_back(node);
  return int(m.nodes.size()) - 1;
}

int add_camera_node(tinygltf::Model& m, const Camera& cam, const ImageSize& image, double scale) {
  tinygltf::Camera c;
  c.name = "camera";
  c.type = "perspective";
  c.perspective.yfov = deg_to_rad(cam.fov_deg);
  c.perspective.aspectRatio = double(image.width) / image.height;
  c.perspective.znear = 0.001;
  c.perspective.zfar = 1000;
  m.cameras.push_back(c);
  // A glTF camera looks down its local -Z with +Y up.
  Eigen::Matrix3d rot;
  rot.col(0) = cam.right();
  rot.col(1) = cam.true_up();
  rot.col(2) = -cam.forward();
  const Eigen::Quaterniond q(rot);
  tinygltf::Node node;
  node.name = "camera";
  node.camera = int(m.cameras.size()) - 1;
  node.rotation = {q.x(), q.y(), q.z(), q.w()};
  const Vec3 t = cam.position * scale;
  node.translation = {t.x(), t.y(), t.z()};
  m.nodes.push_back(node);
  return int(m.nodes.size()) - 1;
}

tinygltf::Model build_model(const Assembly& a) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "Serpentine " SERPENTINE_VERSION_STRING;
  BufferBuilder b(m);
  std::map<std::string, int> materials;
  const double s = a.metres_per_unit;
  tinygltf::Node root;
  root.name = "serpentine";
  for (const Part& part : a.parts) {
    const TriangleMesh& mesh = part.mesh;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = material_index(m, materials, part.material);
    prim.attributes["POSITION"] = vec3_accessor(m, b, mesh.positions, s, true, false);
    if (!mesh.normals.empty()) prim.attributes["NORMAL"] = vec3_accessor(m, b, mesh.normals, 1, false, true);
    if (!mesh.uvs.empty()) {
      std::vector<float> uv;
      for (const Vec2& t : mesh.uvs) uv.insert(uv.end(), {float(t.x()), float(t.y())});
      const int view = b.view(uv.data(), uv.size() * sizeof(float), kArrayBuffer);
      prim.attributes["TEXCOORD_0"] =
          add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, mesh.uvs.size(), TINYGLTF_TYPE_VEC2);
    }
    std::vector<std::uint32_t> idx;
    for (const auto& t : mesh.triangles)
      idx.insert(idx.end(), {std::uint32_t(t[0]), std::uint32_t(t[1]), std::uint32_t(t[2])});
    const int view = b.view(idx.data(), idx.size() * sizeof(std::uint32_t), kElementArrayBuffer);
    prim.indices =
        add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, idx.size(), TINYGLTF_TYPE_SCALAR);
    root.children.push_back(add_mesh_node(m, part.name, std::move(prim)));
  }
  for (const Line& line : a.lines) {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_LINE_STRIP;
    prim.material = material_index(m, materials, line.material);
    prim.attributes["POSITION"] = vec3_accessor(m, b, line.points, s, true, false);
    root.children.push_back(add_mesh_node(m, line.name, std::move(prim)));
  }
  root.children.push_back(add_camera_node(m, a.camera, a.image, s));
  m.nodes.push_back(root);
  tinygltf::Scene scene;
  scene.name = "serpentine";
  scene.nodes = {int(m.nodes.size()) - 1};
  m.scenes.push_back(scene);
  m.defaultScene = 0;
  return m;
}

std::string serialize(const tinygltf::Model& m, bool binary) {
  std::ostringstream out;
  tinygltf::TinyGLTF writer;
  writer.WriteGltfSceneToStream(&m, out, !binary, binary);
  return out.str();
}

}  // namespace

GltfFiles write_gltf(const Assembly& a, const std::string& bin_name) {
  const tinygltf::Model m = build_model(a);
  // tinygltf's stream writer embeds buffers as data URIs; point the buffer at the .bin instead.
  nlohmann::json doc = nlohmann::json::parse(serialize(m, false));
  doc["buffers"][0]["uri"] = bin_name;
  const auto& data = m.buffers[0].data;
  return {doc.dump(2) + "\n", std::string(data.begin(), data.end())};
}

std::string write_glb(const Assembly& a) { return serialize(build_model(a), true); }

}  // namespace serpentine
