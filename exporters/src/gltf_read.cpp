// SPDX-License-Identifier: GPL-3.0-or-later
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <optional>

#include <fmt/format.h>

#include "asset_read.h"
#include "gltf_check.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/exporters/gltf.h"

namespace serpentine {
namespace {

using Mat4 = Eigen::Matrix4d;

Mat4 local_transform(const tinygltf::Node& n) {
  Mat4 m = Mat4::Identity();
  if (n.matrix.size() == 16) {
    for (int i = 0; i < 16; ++i) m(i % 4, i / 4) = n.matrix[std::size_t(i)];
    return m;
  }
  Eigen::Affine3d t = Eigen::Affine3d::Identity();
  if (n.translation.size() == 3) t.translate(Vec3(n.translation[0], n.translation[1], n.translation[2]));
  if (n.rotation.size() == 4)
    t.rotate(Eigen::Quaterniond(n.rotation[3], n.rotation[0], n.rotation[1], n.rotation[2]));
  if (n.scale.size() == 3) t.scale(Vec3(n.scale[0], n.scale[1], n.scale[2]));
  return t.matrix();
}

/// Reads accessor `index` as doubles, `width` per element: floats, integers (normalised to [0, 1] or
/// [-1, 1] when the accessor says so), each bound checked against its buffer before it is read.
std::vector<double> read_accessor(const tinygltf::Model& m, int index, int width, const std::string& file) {
  if (index < 0 || std::size_t(index) >= m.accessors.size())
    throw InputError(file, "glTF", "an accessor index is out of range");
  const tinygltf::Accessor& a = m.accessors[std::size_t(index)];
  // The type the attribute needs (POSITION: VEC3), as the validator's ACCESSOR_INVALID_TYPE: a
  // SCALAR or MAT4 read as VEC3 was taken three numbers at a time.
  if (tinygltf::GetNumComponentsInType(std::uint32_t(a.type)) != width || a.type == TINYGLTF_TYPE_MAT2)
    throw InputError(file, fmt::format("glTF /accessors/{}/type", index),
                     fmt::format("{} components a value expected, got {}", width,
                                 tinygltf::GetNumComponentsInType(std::uint32_t(a.type))));
  if (a.bufferView < 0 || std::size_t(a.bufferView) >= m.bufferViews.size())
    throw InputError(file, "glTF", "sparse or view-less accessors are not supported");
  const tinygltf::BufferView& v = m.bufferViews[std::size_t(a.bufferView)];
  if (v.buffer < 0 || std::size_t(v.buffer) >= m.buffers.size())
    throw InputError(file, "glTF", "a buffer view's buffer index is out of range");
  const auto& data = m.buffers[std::size_t(v.buffer)].data;
  const int comp = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
  if (comp <= 0)
    throw InputError(file, "glTF", "unsupported accessor component type " + std::to_string(a.componentType));
  const std::size_t element = std::size_t(comp * width);
  const std::size_t stride = v.byteStride ? v.byteStride : element;
  // Bounds in a form that cannot wrap: the view lies in its buffer, the accessor in its view.
  if (v.byteOffset > data.size() || v.byteLength > data.size() - v.byteOffset || stride < element)
    throw InputError(file, "glTF", "a buffer view reaches past the end of its buffer");
  if (a.count > 0 && (a.byteOffset > v.byteLength || element > v.byteLength - a.byteOffset ||
                      (a.count - 1) > (v.byteLength - a.byteOffset - element) / stride))
    throw InputError(file, "glTF", "an accessor reaches past the end of its buffer view");
  const std::size_t start = v.byteOffset + a.byteOffset;
  const bool norm = a.normalized;
  std::vector<double> out;
  out.reserve(a.count * std::size_t(width));
  for (std::size_t i = 0; i < a.count; ++i)
    for (int k = 0; k < width; ++k) {
      const unsigned char* p = data.data() + start + i * stride + std::size_t(k * comp);
      auto get = [p](auto value) {
        std::memcpy(&value, p, sizeof value);
        return value;
      };
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT:
          out.push_back(get(float{}));
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT:
          out.push_back(get(std::uint32_t{}));
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT:
          out.push_back(get(std::uint16_t{}) / (norm ? 65535.0 : 1.0));
          break;
        case TINYGLTF_COMPONENT_TYPE_SHORT:
          out.push_back(norm ? std::max(get(std::int16_t{}) / 32767.0, -1.0) : get(std::int16_t{}));
          break;
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          out.push_back(*p / (norm ? 255.0 : 1.0));
          break;
        case TINYGLTF_COMPONENT_TYPE_BYTE:
          out.push_back(norm ? std::max(get(std::int8_t{}) / 127.0, -1.0) : get(std::int8_t{}));
          break;
        default:
          throw InputError(file, "glTF",
                           "unsupported accessor component type " + std::to_string(a.componentType));
      }
    }
  for (double x : out)
    if (!std::isfinite(x)) throw InputError(file, "glTF", "an accessor holds a value that is not finite");
  return out;
}

/// The number of components of an accessor's type (VEC3: 3), 0 for matrices and unknown types.
int width_of(const tinygltf::Model& m, int accessor) {
  if (accessor < 0 || std::size_t(accessor) >= m.accessors.size()) return 0;
  switch (m.accessors[std::size_t(accessor)].type) {
    case TINYGLTF_TYPE_SCALAR:
      return 1;
    case TINYGLTF_TYPE_VEC2:
      return 2;
    case TINYGLTF_TYPE_VEC3:
      return 3;
    case TINYGLTF_TYPE_VEC4:
      return 4;
    default:
      return 0;
  }
}

/// A glTF textureInfo as our reference: the texture's image (our Assembly::textures has one entry per
/// glTF image) and its sampler.
TextureRef texture_ref(const tinygltf::Model& m, int index, int texcoord, double scale) {
  TextureRef t;
  if (index < 0 || std::size_t(index) >= m.textures.size()) return t;
  const tinygltf::Texture& g = m.textures[std::size_t(index)];
  if (g.source < 0 || std::size_t(g.source) >= m.images.size()) return t;
  t.texture = g.source;
  t.texcoord = std::max(texcoord, 0);
  t.scale = scale;
  if (g.sampler >= 0 && std::size_t(g.sampler) < m.samplers.size()) {
    const tinygltf::Sampler& s = m.samplers[std::size_t(g.sampler)];
    t.mag_filter = s.magFilter, t.min_filter = s.minFilter, t.wrap_s = s.wrapS, t.wrap_t = s.wrapT;
  }
  return t;
}

Material read_material(const tinygltf::Model& m, int index) {
  Material mat;
  if (index < 0 || std::size_t(index) >= m.materials.size()) return mat;
  const tinygltf::Material& g = m.materials[std::size_t(index)];
  const tinygltf::PbrMetallicRoughness& pbr = g.pbrMetallicRoughness;
  mat.name = g.name.empty() ? "material_" + std::to_string(index) : g.name;
  const auto& c = pbr.baseColorFactor;
  if (c.size() == 4) mat.base_color = {c[0], c[1], c[2], c[3]};
  mat.metallic = pbr.metallicFactor;
  mat.roughness = pbr.roughnessFactor;
  if (g.emissiveFactor.size() == 3)
    mat.emissive = Vec3(g.emissiveFactor[0], g.emissiveFactor[1], g.emissiveFactor[2]);
  mat.alpha_mode = g.alphaMode == "BLEND"  ? AlphaMode::blend
                   : g.alphaMode == "MASK" ? AlphaMode::mask
                                           : AlphaMode::opaque;
  mat.alpha_cutoff = g.alphaCutoff;
  mat.double_sided = g.doubleSided;
  mat.base_color_texture = texture_ref(m, pbr.baseColorTexture.index, pbr.baseColorTexture.texCoord, 1);
  mat.metallic_roughness_texture =
      texture_ref(m, pbr.metallicRoughnessTexture.index, pbr.metallicRoughnessTexture.texCoord, 1);
  mat.normal_texture = texture_ref(m, g.normalTexture.index, g.normalTexture.texCoord, g.normalTexture.scale);
  mat.occlusion_texture =
      texture_ref(m, g.occlusionTexture.index, g.occlusionTexture.texCoord, g.occlusionTexture.strength);
  mat.emissive_texture = texture_ref(m, g.emissiveTexture.index, g.emissiveTexture.texCoord, 1);
  return mat;
}

/// A glTF image as an encoded texture: its bytes as they are in the file (see keep_encoded).
Texture read_texture(const tinygltf::Image& image, int index) {
  Texture t;
  t.name = image.name;
  if (t.name.empty() && !image.uri.empty() && image.uri.rfind("data:", 0) != 0)
    t.name = std::filesystem::path(image.uri).stem().string();
  if (t.name.empty()) t.name = "image_" + std::to_string(index);
  t.bytes.assign(image.image.begin(), image.image.end());
  const std::string type = encoded_image_type(t.bytes);
  t.mime_type = type.empty() ? image.mimeType : type;
  return t;
}

/// tinygltf's image callback: keep the encoded bytes (a texture is copied, never decoded and re-encoded).
bool keep_encoded(tinygltf::Image* image, const int, std::string*, std::string*, int, int,
                  const unsigned char* bytes, int size, void*) {
  image->image.assign(bytes, bytes + size);
  image->as_is = true;
  return true;
}

void read_primitive(const tinygltf::Model& m, const tinygltf::Primitive& prim, const std::string& name,
                    const std::vector<std::string>& path, const Mat4& world, Assembly& out,
                    const std::string& file) {
  const auto pos_it = prim.attributes.find("POSITION");
  if (pos_it == prim.attributes.end()) return;
  if (pos_it->second >= 0 && std::size_t(pos_it->second) < m.accessors.size() &&
      m.accessors[std::size_t(pos_it->second)].componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
    throw InputError(file, fmt::format("glTF /accessors/{}/componentType", pos_it->second),
                     "POSITION as floats (5126) expected");
  if (prim.indices >= 0 && std::size_t(prim.indices) < m.accessors.size()) {
    const int c = m.accessors[std::size_t(prim.indices)].componentType;
    if (c != TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE && c != TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT &&
        c != TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT)
      throw InputError(file, fmt::format("glTF /accessors/{}/componentType", prim.indices),
                       "indices as unsigned bytes, shorts or ints (5121, 5123, 5125) expected");
  }
  const std::vector<double> pos = read_accessor(m, pos_it->second, 3, file);
  auto point = [&](std::size_t i) {
    return Vec3((world * Eigen::Vector4d(pos[3 * i], pos[3 * i + 1], pos[3 * i + 2], 1)).head<3>());
  };
  const std::size_t n = pos.size() / 3;
  if (prim.mode == TINYGLTF_MODE_LINE_STRIP) {
    Line line{name, {}, read_material(m, prim.material)};
    for (std::size_t i = 0; i < n; ++i) line.points.push_back(point(i));
    out.lines.push_back(std::move(line));
    return;
  }
  if (prim.mode != TINYGLTF_MODE_TRIANGLES) return;
  Part part;
  part.name = name;
  part.path = path;
  part.material = read_material(m, prim.material);
  // An attribute as `width` doubles per vertex, one per position or refused.
  auto attribute = [&](const std::string& key, int width) -> std::vector<double> {
    const auto it = prim.attributes.find(key);
    if (it == prim.attributes.end()) return {};
    std::vector<double> v = read_accessor(m, it->second, width, file);
    if (v.size() != n * std::size_t(width))
      throw InputError(file, "glTF",
                       fmt::format("{} of mesh '{}' has {} values, {} (one per position) expected", key, name,
                                   v.size() / std::size_t(width), n));
    return v;
  };
  const Eigen::Matrix3d normal_matrix = world.topLeftCorner<3, 3>().inverse().transpose();
  for (std::size_t i = 0; i < n; ++i) part.mesh.positions.push_back(point(i));
  const std::vector<double> nv = attribute("NORMAL", 3);
  for (std::size_t i = 0; i < nv.size() / 3; ++i) {
    const Vec3 v = normal_matrix * Vec3(nv[3 * i], nv[3 * i + 1], nv[3 * i + 2]);
    part.mesh.normals.push_back(v.norm() > 0 ? Vec3(v.normalized()) : Vec3(0, 0, 1));
  }
  for (int set = 0;; ++set) {
    const std::vector<double> t = attribute("TEXCOORD_" + std::to_string(set), 2);
    if (t.empty()) break;
    std::vector<Vec2>& uv = set == 0 ? part.mesh.uvs : part.mesh.more_uvs.emplace_back();
    for (std::size_t i = 0; i < n; ++i) uv.emplace_back(t[2 * i], t[2 * i + 1]);
  }
  if (const auto it = prim.attributes.find("COLOR_0"); it != prim.attributes.end()) {
    const int w = width_of(m, it->second) == 3 ? 3 : 4;
    const std::vector<double> c = attribute("COLOR_0", w);
    for (std::size_t i = 0; i < n; ++i)
      part.mesh.colors.push_back({c[w * i], c[w * i + 1], c[w * i + 2], w == 4 ? c[w * i + 3] : 1.0});
  }
  std::vector<double> idx;
  if (prim.indices >= 0)
    idx = read_accessor(m, prim.indices, 1, file);
  else
    for (std::size_t i = 0; i < n; ++i) idx.push_back(double(i));
  for (std::size_t i = 0; i + 2 < idx.size(); i += 3) {
    std::array<int, 3> t{};
    for (int k = 0; k < 3; ++k) {
      const double v = idx[i + std::size_t(k)];
      if (v < 0 || v >= double(n)) throw InputError(file, "glTF", "a triangle index is out of range");
      t[std::size_t(k)] = int(v);
    }
    part.mesh.triangles.push_back(t);
  }
  // A mirroring transform turns the winding: keep the faces counter-clockwise seen from outside.
  if (world.topLeftCorner<3, 3>().determinant() < 0)
    for (auto& t : part.mesh.triangles) std::swap(t[1], t[2]);
  out.parts.push_back(std::move(part));
}

/// The node's camera as the assembly's, when it is a perspective camera (else false). A camera
/// Embree cannot trace from (a position of 1e308 tripped its ray assertion) or an image shape that
/// cannot be allocated (an aspect ratio of 4473925) is refused.
bool read_camera(const tinygltf::Model& m, const tinygltf::Node& node, const Mat4& world, Assembly& out,
                 const std::string& file) {
  const tinygltf::Camera& c = m.cameras.at(std::size_t(node.camera));
  if (c.type != "perspective") return false;
  const std::string field = fmt::format("cameras[{}]", node.camera);
  if (!world.allFinite() || world.block<3, 1>(0, 3).cwiseAbs().maxCoeff() > 1e12)
    throw InputError(file, field, "a camera placed at finite coordinates within 1e12 expected");
  if (!(std::abs(world.topLeftCorner<3, 3>().determinant()) > 1e-12))
    throw InputError(file, fmt::format("glTF /nodes of cameras[{}]", node.camera),
                     "a camera node whose transform can be inverted expected (no zero scale)");
  if (!(c.perspective.yfov > 0 && c.perspective.yfov < 3.14))
    throw InputError(
        file, field + ".perspective.yfov",
        fmt::format("a vertical field of view in (0, pi) radians expected, got {}", c.perspective.yfov));
  // The image is 960 pixels high and as wide as the aspect ratio makes it; the still refuses more
  // than 16384 pixels a side.
  if (c.perspective.aspectRatio != 0 &&
      !(c.perspective.aspectRatio >= 1.0 / 16384 && c.perspective.aspectRatio <= 16384))
    throw InputError(
        file, field + ".perspective.aspectRatio",
        fmt::format("an aspect ratio from 1/16384 to 16384 expected, got {}", c.perspective.aspectRatio));
  out.camera.position = world.block<3, 1>(0, 3);
  out.camera.look_at = out.camera.position - world.block<3, 1>(0, 2).normalized();
  out.camera.up = world.block<3, 1>(0, 1).normalized();
  out.camera.fov_deg = rad_to_deg(c.perspective.yfov);
  out.image.height = 960;
  out.image.width =
      c.perspective.aspectRatio > 0 ? std::max(1, int(std::lround(960 * c.perspective.aspectRatio))) : 1280;
  return true;
}

}  // namespace

Assembly read_gltf(const std::filesystem::path& path) {
  return read_gltf_bytes(read_file(path), path.string(), path.parent_path().string());
}

Assembly read_gltf_bytes(const std::string& bytes, const std::string& source, const std::string& base) {
  const std::filesystem::path path(source);
  check_gltf_document(bytes, source);
  tinygltf::TinyGLTF loader;
  loader.SetImageLoader(keep_encoded, nullptr);
  // Buffers and images in files of their own are read as every input is (read_file: a regular file,
  // never a FIFO or a device), and the first refusal is the error the user sees.
  std::optional<InputError> refused;
  // FileExists as a status, not tinygltf's fopen, which waits forever on a FIFO.
  tinygltf::FsCallbacks fs{
      [](const std::string& p, void*) {
        std::error_code ec;
        return std::filesystem::exists(p, ec);
      },
      [](const std::string& p, void*) { return p; },
      [](std::vector<unsigned char>* out, std::string* err, const std::string& file, void* user) {
        try {
          const std::string data = read_file(file);
          out->assign(data.begin(), data.end());
          return true;
        } catch (const InputError& e) {
          auto* first = static_cast<std::optional<InputError>*>(user);
          if (!*first) *first = e;
          if (err) *err += e.what();
          return false;
        }
      },
      &tinygltf::WriteWholeFile, &refused};
  loader.SetFsCallbacks(fs);
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  const bool ok =
      binary
          ? loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                        unsigned(bytes.size()), base)
          : loader.LoadASCIIFromString(&m, &err, &warn, bytes.data(), unsigned(bytes.size()), base);
  if (refused) throw *refused;  // "<file>: file: ..." of the buffer or image named inside
  if (!ok) {
    std::string first = err.empty() ? "cannot be loaded" : err.substr(0, err.find('\n'));
    throw InputError(path.string(), "glTF", first);
  }
  Assembly out;
  out.metres_per_unit = 1;
  out.camera.position = {0, 0, 0};
  bool have_camera = false;
  // Walk the default scene's node tree with world transforms.
  const int scene = m.defaultScene >= 0 ? m.defaultScene : 0;
  if (m.scenes.empty()) throw InputError(path.string(), "glTF", "the file has no scene");
  if (std::size_t(scene) >= m.scenes.size())
    throw InputError(path.string(), "glTF /scene",
                     fmt::format("a scene index below {} expected, got {}", m.scenes.size(), scene));
  for (std::size_t i = 0; i < m.images.size(); ++i) out.textures.push_back(read_texture(m.images[i], int(i)));
  struct Visit {
    int node;
    Mat4 parent;
    std::vector<std::string> path;
  };
  std::vector<Visit> stack;
  std::vector<char> seen(m.nodes.size(), 0);
  std::map<std::string, int> names;
  for (int n : m.scenes.at(std::size_t(scene)).nodes) stack.push_back({n, Mat4::Identity(), {}});
  std::reverse(stack.begin(), stack.end());
  while (!stack.empty()) {
    Visit visit = std::move(stack.back());
    stack.pop_back();
    if (visit.node < 0 || std::size_t(visit.node) >= m.nodes.size())
      throw InputError(path.string(), "glTF", "a node index is out of range");
    // glTF's nodes form trees: a node reached twice is a cycle or a shared child, and refused.
    if (seen[std::size_t(visit.node)]++)
      throw InputError(
          path.string(), "glTF",
          fmt::format("node {} is reached twice (a cycle, or a node with two parents)", visit.node));
    const tinygltf::Node& node = m.nodes[std::size_t(visit.node)];
    if (node.rotation.size() == 4 && std::abs(std::hypot(std::hypot(node.rotation[0], node.rotation[1]),
                                                         std::hypot(node.rotation[2], node.rotation[3])) -
                                              1) > 1e-3)
      throw InputError(path.string(), fmt::format("glTF /nodes/{}/rotation", visit.node),
                       "a unit quaternion expected");
    const Mat4 world = visit.parent * local_transform(node);
    if (!world.allFinite() || world.cwiseAbs().maxCoeff() > 1e12)
      throw InputError(path.string(), fmt::format("glTF /nodes/{}", visit.node),
                       "a transform of finite numbers within 1e12 expected");
    std::vector<std::string> here = visit.path;
    here.push_back(node.name.empty() ? "node_" + std::to_string(visit.node) : node.name);
    if (node.mesh >= 0) {
      if (std::size_t(node.mesh) >= m.meshes.size())
        throw InputError(path.string(), "glTF", "a mesh index is out of range");
      const tinygltf::Mesh& mesh = m.meshes[std::size_t(node.mesh)];
      const std::string part_name = node.name.empty() && !mesh.name.empty() ? mesh.name : here.back();
      for (const auto& prim : mesh.primitives)
        read_primitive(m, prim, unique_part_name(part_name, names), here, world, out, path.string());
    }
    if (node.camera >= 0 && std::size_t(node.camera) >= m.cameras.size())
      throw InputError(
          path.string(), fmt::format("glTF /nodes/{}/camera", visit.node),
          fmt::format("a camera index below {} expected, got {}", m.cameras.size(), node.camera));
    if (visit.path.size() >= 1000)
      throw InputError(path.string(), fmt::format("glTF /nodes/{}", visit.node),
                       "a node tree at most 1000 levels deep expected");
    if (node.camera >= 0 && !have_camera) have_camera = read_camera(m, node, world, out, path.string());
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it)
      stack.push_back({*it, world, here});
  }
  if (out.parts.empty()) throw InputError(path.string(), "glTF", "no triangle meshes to render");
  if (!have_camera) frame_from_z(out);
  return out;
}

}  // namespace serpentine
