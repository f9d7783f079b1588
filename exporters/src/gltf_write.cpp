// SPDX-License-Identifier: GPL-3.0-or-later
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cstring>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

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

bool same_texture_ref(const TextureRef& a, const TextureRef& b) {
  return a.texture == b.texture && a.texcoord == b.texcoord && a.scale == b.scale &&
         a.mag_filter == b.mag_filter && a.min_filter == b.min_filter && a.wrap_s == b.wrap_s &&
         a.wrap_t == b.wrap_t;
}

bool same_material(const Material& a, const Material& b) {
  const Color &x = a.base_color, &y = b.base_color;
  bool same = a.name == b.name && x.r == y.r && x.g == y.g && x.b == y.b && x.a == y.a &&
              a.metallic == b.metallic && a.roughness == b.roughness && a.emissive == b.emissive &&
              a.alpha() == b.alpha() && a.alpha_cutoff == b.alpha_cutoff && a.double_sided == b.double_sided;
  for (std::size_t i = 0; i < 5 && same; ++i) same = same_texture_ref(*a.textures()[i], *b.textures()[i]);
  return same;
}

/// The model's materials, textures and samplers, each written once.
class MaterialTable {
 public:
  explicit MaterialTable(tinygltf::Model& m) : m_(m) {}

  int material(const Material& mat) {
    for (const auto& [known, index] : known_)
      if (same_material(known, mat)) return index;
    tinygltf::Material g;
    g.name = mat.name;
    // Two different materials of one name (from two assets): glTF allows it, but importers merge
    // materials by name, so the second is renamed.
    for (const auto& [known, index] : known_)
      if (known.name == mat.name) g.name = mat.name + "." + std::to_string(known_.size());
    auto& pbr = g.pbrMetallicRoughness;
    pbr.baseColorFactor = {mat.base_color.r, mat.base_color.g, mat.base_color.b, mat.base_color.a};
    pbr.metallicFactor = mat.metallic;
    pbr.roughnessFactor = mat.roughness;
    g.alphaMode = mat.alpha() == AlphaMode::blend  ? "BLEND"
                  : mat.alpha() == AlphaMode::mask ? "MASK"
                                                   : "OPAQUE";
    if (mat.alpha() == AlphaMode::mask) g.alphaCutoff = mat.alpha_cutoff;
    g.doubleSided = mat.double_sided;
    if (mat.emissive != Vec3::Zero())
      g.emissiveFactor = {mat.emissive.x(), mat.emissive.y(), mat.emissive.z()};
    if (mat.base_color_texture) set(pbr.baseColorTexture, mat.base_color_texture);
    if (mat.metallic_roughness_texture) set(pbr.metallicRoughnessTexture, mat.metallic_roughness_texture);
    if (mat.emissive_texture) set(g.emissiveTexture, mat.emissive_texture);
    if (mat.normal_texture) {
      set(g.normalTexture, mat.normal_texture);
      g.normalTexture.scale = mat.normal_texture.scale;
    }
    if (mat.occlusion_texture) {
      set(g.occlusionTexture, mat.occlusion_texture);
      g.occlusionTexture.strength = mat.occlusion_texture.scale;
    }
    m_.materials.push_back(g);
    known_.emplace_back(mat, int(m_.materials.size()) - 1);
    return known_.back().second;
  }

 private:
  template <class Info>
  void set(Info& info, const TextureRef& t) {
    info.index = texture(t);
    info.texCoord = t.texcoord;
  }
  int texture(const TextureRef& t) {
    tinygltf::Sampler s;
    s.magFilter = t.mag_filter, s.minFilter = t.min_filter, s.wrapS = t.wrap_s, s.wrapT = t.wrap_t;
    int sampler = -1;
    for (std::size_t i = 0; i < m_.samplers.size() && sampler < 0; ++i)
      if (m_.samplers[i].magFilter == s.magFilter && m_.samplers[i].minFilter == s.minFilter &&
          m_.samplers[i].wrapS == s.wrapS && m_.samplers[i].wrapT == s.wrapT)
        sampler = int(i);
    if (sampler < 0) m_.samplers.push_back(s), sampler = int(m_.samplers.size()) - 1;
    for (std::size_t i = 0; i < m_.textures.size(); ++i)
      if (m_.textures[i].source == t.texture && m_.textures[i].sampler == sampler) return int(i);
    tinygltf::Texture g;
    g.source = t.texture;  // images are written in the assembly's order
    g.sampler = sampler;
    m_.textures.push_back(g);
    return int(m_.textures.size()) - 1;
  }

  tinygltf::Model& m_;
  std::vector<std::pair<Material, int>> known_;
};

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

/// Illuminance of a light of relative intensity 1 (the still's key light is 0.85), lux. Blender's
/// importer divides lux by 683 (lumens per watt): the key light arrives as a sun of strength 3.
constexpr double kLuxPerLight = 683 * 3 / 0.85;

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
  // The still's lights ride with the camera (KHR_lights_punctual: a directional light shines down
  // its local -Z), so a plain import renders lit as the still is.
  for (const CameraLight& l : camera_lights(cam)) {
    tinygltf::Light light;
    light.name = l.name;
    light.type = "directional";
    light.color = {1, 1, 1};
    light.intensity = kLuxPerLight * l.intensity;
    m.lights.push_back(light);
    const Vec3 local(l.direction.dot(cam.right()), l.direction.dot(cam.true_up()),
                     -l.direction.dot(cam.forward()));
    const Eigen::Quaterniond lq = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitZ(), local);
    tinygltf::Node ln;
    ln.name = std::string(l.name) + "_light";
    ln.rotation = {lq.x(), lq.y(), lq.z(), lq.w()};
    tinygltf::Value::Object ext{{"light", tinygltf::Value(int(m.lights.size()) - 1)}};
    ln.extensions["KHR_lights_punctual"] = tinygltf::Value(ext);
    m.nodes.push_back(ln);
    node.children.push_back(int(m.nodes.size()) - 1);
  }
  m.nodes.push_back(node);
  return int(m.nodes.size()) - 1;
}

/// A float accessor of `width` components per vertex.
template <class V>
int float_accessor(tinygltf::Model& m, BufferBuilder& b, const std::vector<V>& values, int width, int type) {
  std::vector<float> f;
  f.reserve(values.size() * std::size_t(width));
  for (const V& v : values)
    for (int k = 0; k < width; ++k) f.push_back(float(v[k]));
  const int view = b.view(f.data(), f.size() * sizeof(float), kArrayBuffer);
  return add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_FLOAT, values.size(), type);
}

/// The model; textures as files named `texture_files` (a .gltf), or inside the buffer when it is empty (a
/// .glb).
tinygltf::Model build_model(const Assembly& a, const std::vector<std::string>& texture_files) {
  tinygltf::Model m;
  m.asset.version = "2.0";
  m.asset.generator = "Serpentine " SERPENTINE_VERSION_STRING;
  BufferBuilder b(m);
  MaterialTable materials(m);
  for (std::size_t i = 0; i < a.textures.size(); ++i) {
    const Texture& t = a.textures[i];
    tinygltf::Image image;
    image.name = t.name;
    if (texture_files.empty()) {
      image.bufferView = b.view(t.bytes.data(), t.bytes.size(), 0);
      image.mimeType = t.mime_type;
    } else {
      image.uri = texture_files[i];
    }
    m.images.push_back(image);
  }
  const double s = a.metres_per_unit;
  tinygltf::Node root;
  root.name = "serpentine";
  // The nodes a part sat under in the asset it came from (Part::path without its own), as empty
  // nodes: names and hierarchy kept, transforms already applied to the positions.
  std::map<std::vector<std::string>, int> groups;
  auto adopt = [&](int parent, int child) {  // by index: m.nodes grows as nodes are added
    (parent < 0 ? root.children : m.nodes[std::size_t(parent)].children).push_back(child);
  };
  auto parent_of = [&](const Part& part) {
    int parent = -1;  // the root
    std::vector<std::string> prefix;
    for (std::size_t k = 0; k + 1 < part.path.size(); ++k) {
      prefix.push_back(part.path[k]);
      auto it = groups.find(prefix);
      if (it == groups.end()) {
        tinygltf::Node group;
        group.name = part.path[k];
        m.nodes.push_back(group);
        it = groups.emplace(prefix, int(m.nodes.size()) - 1).first;
        adopt(parent, it->second);
      }
      parent = it->second;
    }
    return parent;
  };
  for (const Part& part : a.parts) {
    const TriangleMesh& mesh = part.mesh;
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_TRIANGLES;
    prim.material = materials.material(part.material);
    prim.attributes["POSITION"] = vec3_accessor(m, b, mesh.positions, s, true, false);
    if (!mesh.normals.empty()) prim.attributes["NORMAL"] = vec3_accessor(m, b, mesh.normals, 1, false, true);
    if (!mesh.uvs.empty()) {
      prim.attributes["TEXCOORD_0"] = float_accessor(m, b, mesh.uvs, 2, TINYGLTF_TYPE_VEC2);
      for (std::size_t k = 0; k < mesh.more_uvs.size(); ++k)
        prim.attributes["TEXCOORD_" + std::to_string(k + 1)] =
            float_accessor(m, b, mesh.more_uvs[k], 2, TINYGLTF_TYPE_VEC2);
    }
    if (!mesh.colors.empty()) {
      std::vector<Eigen::Vector4d> c;
      for (const Color& x : mesh.colors) c.emplace_back(x.r, x.g, x.b, x.a);
      prim.attributes["COLOR_0"] = float_accessor(m, b, c, 4, TINYGLTF_TYPE_VEC4);
    }
    std::vector<std::uint32_t> idx;
    for (const auto& t : mesh.triangles)
      idx.insert(idx.end(), {std::uint32_t(t[0]), std::uint32_t(t[1]), std::uint32_t(t[2])});
    const int view = b.view(idx.data(), idx.size() * sizeof(std::uint32_t), kElementArrayBuffer);
    prim.indices =
        add_accessor(m, view, TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT, idx.size(), TINYGLTF_TYPE_SCALAR);
    const int parent = parent_of(part);
    adopt(parent, add_mesh_node(m, part.name, std::move(prim)));
  }
  for (const Line& line : a.lines) {
    tinygltf::Primitive prim;
    prim.mode = TINYGLTF_MODE_LINE_STRIP;
    prim.material = materials.material(line.material);
    prim.attributes["POSITION"] = vec3_accessor(m, b, line.points, s, true, false);
    root.children.push_back(add_mesh_node(m, line.name, std::move(prim)));
  }
  root.children.push_back(add_camera_node(m, a.camera, a.image, s));
  if (a.up_from_camera) {  // glTF's +Y up: the root turns the scene's up (the camera's up vector) to it
    const Eigen::Quaterniond q = up_rotation(a.camera);
    if (q.vec().norm() > 1e-12) root.rotation = {q.x(), q.y(), q.z(), q.w()};
  }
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
  writer.SetImageWriter(nullptr, nullptr);  // images are already encoded: bufferViews or the uris given
  writer.WriteGltfSceneToStream(&m, out, !binary, binary);
  return out.str();
}

}  // namespace

std::vector<std::string> texture_file_names(const Assembly& a, const std::string& stem) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < a.textures.size(); ++i) {
    std::string name = a.textures[i].name;
    for (char& c : name)
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_' && c != '.') c = '_';
    const std::string ext = a.textures[i].mime_type == "image/jpeg" ? ".jpg" : ".png";
    std::string file = stem + "_" + name + ext;
    for (int k = 2; std::find(out.begin(), out.end(), file) != out.end(); ++k)
      file = stem + "_" + name + "_" + std::to_string(k) + ext;
    out.push_back(file);
  }
  return out;
}

Eigen::Quaterniond up_rotation(const Camera& camera) {
  return Eigen::Quaterniond::FromTwoVectors(camera.up.normalized(), Vec3::UnitY());
}

GltfFiles write_gltf(const Assembly& a, const std::string& bin_name,
                     const std::vector<std::string>& texture_files) {
  if (texture_files.size() != a.textures.size())
    throw std::invalid_argument("write_gltf: one file name per texture expected");
  const tinygltf::Model m = build_model(a, texture_files);
  // tinygltf's stream writer embeds buffers as data URIs; point the buffer at the .bin instead.
  nlohmann::json doc = nlohmann::json::parse(serialize(m, false));
  doc["buffers"][0]["uri"] = bin_name;
  const auto& data = m.buffers[0].data;
  return {doc.dump(2) + "\n", std::string(data.begin(), data.end())};
}

std::string write_glb(const Assembly& a) { return serialize(build_model(a, {}), true); }

}  // namespace serpentine
