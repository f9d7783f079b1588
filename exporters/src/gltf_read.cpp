// SPDX-License-Identifier: GPL-3.0-or-later
#include <tiny_gltf.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstring>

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

/// Reads accessor `index` as doubles, `width` per element (floats; unsigned ints for indices).
std::vector<double> read_accessor(const tinygltf::Model& m, int index, int width, const std::string& file) {
  const tinygltf::Accessor& a = m.accessors.at(std::size_t(index));
  if (a.bufferView < 0) throw InputError(file, "glTF", "sparse or view-less accessors are not supported");
  const tinygltf::BufferView& v = m.bufferViews.at(std::size_t(a.bufferView));
  const auto& data = m.buffers.at(std::size_t(v.buffer)).data;
  const int comp = tinygltf::GetComponentSizeInBytes(std::uint32_t(a.componentType));
  const std::size_t stride = v.byteStride ? v.byteStride : std::size_t(comp * width);
  const std::size_t start = v.byteOffset + a.byteOffset;
  if (a.count > 0 && start + stride * (a.count - 1) + std::size_t(comp * width) > data.size())
    throw InputError(file, "glTF", "an accessor reaches past the end of its buffer");
  std::vector<double> out;
  out.reserve(a.count * std::size_t(width));
  for (std::size_t i = 0; i < a.count; ++i)
    for (int k = 0; k < width; ++k) {
      const unsigned char* p = data.data() + start + i * stride + std::size_t(k * comp);
      switch (a.componentType) {
        case TINYGLTF_COMPONENT_TYPE_FLOAT: {
          float f;
          std::memcpy(&f, p, 4);
          out.push_back(f);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_INT: {
          std::uint32_t u;
          std::memcpy(&u, p, 4);
          out.push_back(u);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT: {
          std::uint16_t u;
          std::memcpy(&u, p, 2);
          out.push_back(u);
          break;
        }
        case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE:
          out.push_back(*p);
          break;
        default:
          throw InputError(file, "glTF",
                           "unsupported accessor component type " + std::to_string(a.componentType));
      }
    }
  return out;
}

Material read_material(const tinygltf::Model& m, int index) {
  Material mat;
  if (index < 0) return mat;
  const tinygltf::Material& g = m.materials.at(std::size_t(index));
  mat.name = g.name;
  const auto& c = g.pbrMetallicRoughness.baseColorFactor;
  if (c.size() == 4) mat.base_color = {c[0], c[1], c[2], c[3]};
  mat.metallic = g.pbrMetallicRoughness.metallicFactor;
  mat.roughness = g.pbrMetallicRoughness.roughnessFactor;
  return mat;
}

void read_primitive(const tinygltf::Model& m, const tinygltf::Primitive& prim, const std::string& name,
                    const Mat4& world, Assembly& out, const std::string& file) {
  const auto pos_it = prim.attributes.find("POSITION");
  if (pos_it == prim.attributes.end()) return;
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
  part.material = read_material(m, prim.material);
  const Eigen::Matrix3d normal_matrix = world.topLeftCorner<3, 3>().inverse().transpose();
  for (std::size_t i = 0; i < n; ++i) part.mesh.positions.push_back(point(i));
  const auto nrm = prim.attributes.find("NORMAL");
  if (nrm != prim.attributes.end()) {
    const std::vector<double> nv = read_accessor(m, nrm->second, 3, file);
    for (std::size_t i = 0; i < n; ++i)
      part.mesh.normals.push_back(
          (normal_matrix * Vec3(nv[3 * i], nv[3 * i + 1], nv[3 * i + 2])).normalized());
  }
  const auto uv = prim.attributes.find("TEXCOORD_0");
  if (uv != prim.attributes.end()) {
    const std::vector<double> t = read_accessor(m, uv->second, 2, file);
    for (std::size_t i = 0; i < n; ++i) part.mesh.uvs.emplace_back(t[2 * i], t[2 * i + 1]);
  }
  std::vector<double> idx;
  if (prim.indices >= 0)
    idx = read_accessor(m, prim.indices, 1, file);
  else
    for (std::size_t i = 0; i < n; ++i) idx.push_back(double(i));
  for (std::size_t i = 0; i + 2 < idx.size(); i += 3) {
    const std::array<int, 3> t{int(idx[i]), int(idx[i + 1]), int(idx[i + 2])};
    for (int v : t)
      if (v < 0 || std::size_t(v) >= n) throw InputError(file, "glTF", "a triangle index is out of range");
    part.mesh.triangles.push_back(t);
  }
  out.parts.push_back(std::move(part));
}

void read_camera(const tinygltf::Model& m, const tinygltf::Node& node, const Mat4& world, Assembly& out) {
  const tinygltf::Camera& c = m.cameras.at(std::size_t(node.camera));
  if (c.type != "perspective") return;
  out.camera.position = world.block<3, 1>(0, 3);
  out.camera.look_at = out.camera.position - world.block<3, 1>(0, 2).normalized();
  out.camera.up = world.block<3, 1>(0, 1).normalized();
  out.camera.fov_deg = rad_to_deg(c.perspective.yfov);
  out.image.height = 960;
  out.image.width = c.perspective.aspectRatio > 0 ? int(std::lround(960 * c.perspective.aspectRatio)) : 1280;
}

}  // namespace

Assembly read_gltf(const std::filesystem::path& path) {
  return read_gltf_bytes(read_file(path), path.string(), path.parent_path().string());
}

Assembly read_gltf_bytes(const std::string& bytes, const std::string& source, const std::string& base) {
  const std::filesystem::path path(source);
  tinygltf::TinyGLTF loader;
  tinygltf::Model m;
  std::string err, warn;
  const bool binary = bytes.size() >= 4 && bytes.compare(0, 4, "glTF") == 0;
  const bool ok =
      binary
          ? loader.LoadBinaryFromMemory(&m, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                        unsigned(bytes.size()), base)
          : loader.LoadASCIIFromString(&m, &err, &warn, bytes.data(), unsigned(bytes.size()), base);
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
  std::vector<std::pair<int, Mat4>> stack;
  for (int n : m.scenes.at(std::size_t(scene)).nodes) stack.emplace_back(n, Mat4::Identity());
  while (!stack.empty()) {
    const auto [index, parent] = stack.back();
    stack.pop_back();
    const tinygltf::Node& node = m.nodes.at(std::size_t(index));
    const Mat4 world = parent * local_transform(node);
    if (node.mesh >= 0)
      for (const auto& prim : m.meshes.at(std::size_t(node.mesh)).primitives)
        read_primitive(m, prim, node.name.empty() ? m.meshes[std::size_t(node.mesh)].name : node.name, world,
                       out, path.string());
    if (node.camera >= 0 && !have_camera) read_camera(m, node, world, out), have_camera = true;
    for (auto it = node.children.rbegin(); it != node.children.rend(); ++it) stack.emplace_back(*it, world);
  }
  if (out.parts.empty()) throw InputError(path.string(), "glTF", "no triangle meshes to render");
  if (!have_camera) {  // frame the bounds from +Z
    const auto [lo, hi] = out.bounds();
    out.camera.look_at = (lo + hi) / 2;
    out.camera.position = out.camera.look_at + Vec3(0, 0, 1.5 * (hi - lo).norm());
    out.camera.up = {0, 1, 0};
  }
  return out;
}

}  // namespace serpentine
