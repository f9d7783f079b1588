// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh files read: OBJ by tinyobjloader (objects, groups, MTL materials and their textures), PLY,
// OFF and STL by OpenMesh, glTF and GLB by our glTF reader; or as CGAL's polygon soup (every face
// kept, for the skeleton's repair).
//
// GCC 12 warns of a maybe-uninitialized VectorT inside OpenMesh's property vectors, instantiated
// here; a false positive (the values are copied from constructed ones), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "serpentine/exporters/mesh_read.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>

#include <fmt/format.h>
#include <tiny_obj_loader.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <OpenMesh/Core/System/omstream.hh>
#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <sstream>
#include <tuple>

#include "asset_read.h"
#include "mesh_check.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/volume/volume.h"

namespace serpentine {
namespace {

using Point = CGAL::Simple_cartesian<double>::Point_3;

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  using Color = OpenMesh::Vec3f;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::TexCoord2D |
                   OpenMesh::Attributes::Color);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// CGAL's readers print their complaints to std::cerr; our errors say what matters.
struct QuietCerr {
  std::ostringstream sink;
  std::streambuf* old = std::cerr.rdbuf(sink.rdbuf());
  ~QuietCerr() { std::cerr.rdbuf(old); }
};

// OpenMesh's reader prints its complaints ("complex edge", "PLY header") to its own streams.
struct QuietOpenMesh {
  QuietOpenMesh() { omerr().disable(), omout().disable(), omlog().disable(); }
  ~QuietOpenMesh() { omerr().enable(), omout().enable(), omlog().enable(); }
};

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// A texture file an MTL names, beside it: Windows separators made '/', the name matched without
/// regard to case when it is not there as written (as Blender's importer does). nullopt (with a
/// warning) when it cannot be found or is not a PNG or JPEG (what glTF carries).
std::optional<Texture> mtl_texture(const std::string& name, const std::filesystem::path& dir,
                                   const std::string& source) {
  if (name.empty()) return std::nullopt;
  std::string rel = name;
  std::replace(rel.begin(), rel.end(), '\\', '/');
  std::filesystem::path file = dir / rel;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(file, ec)) {
    const std::string want = lower(std::filesystem::path(rel).filename().string());
    file.clear();
    for (const auto& e : std::filesystem::directory_iterator(dir, ec))
      if (lower(e.path().filename().string()) == want) file = e.path();
  }
  if (file.empty()) {
    logger().warn("{}: the texture {} is not beside it; its material is kept without it", source, name);
    return std::nullopt;
  }
  Texture t;
  t.name = file.stem().string();
  t.bytes = read_file(file);
  t.mime_type = encoded_image_type(t.bytes);
  if (t.mime_type.empty()) {
    logger().warn(
        "{}: the texture {} is neither PNG nor JPEG (what glTF carries); its material is kept without it",
        source, file.string());
    return std::nullopt;
  }
  return t;
}

/// An MTL material as PBR: Kd as the base colour (linear, as Blender reads it), d as alpha, Ke,
/// Pr/Pm when given, else the roughness Blender derives from Ns; map_Kd, map_Ke and the bump or
/// normal map as textures.
Material mtl_material(const tinyobj::material_t& t, const std::filesystem::path& dir, Assembly& out,
                      std::map<std::string, int>& loaded, const std::string& source) {
  Material m;
  m.name = t.name.empty() ? "material" : t.name;
  m.base_color = {t.diffuse[0], t.diffuse[1], t.diffuse[2], std::clamp(double(t.dissolve), 0.0, 1.0)};
  m.emissive = Vec3(t.emission[0], t.emission[1], t.emission[2]);
  m.metallic = std::clamp(double(t.metallic), 0.0, 1.0);
  m.roughness = t.roughness > 0 ? std::clamp(double(t.roughness), 0.0, 1.0)
                                : 1 - std::sqrt(std::clamp(double(t.shininess), 0.0, 1000.0) / 1000);
  auto texture = [&](const std::string& name) {
    TextureRef r;
    if (name.empty()) return r;
    auto it = loaded.find(name);
    if (it == loaded.end()) {
      const std::optional<Texture> tex = mtl_texture(name, dir, source);
      it = loaded.emplace(name, tex ? out.add_texture(*tex) : -1).first;
    }
    r.texture = it->second;
    return r;
  };
  m.base_color_texture = texture(t.diffuse_texname);
  m.emissive_texture = texture(t.emissive_texname);
  m.normal_texture = texture(!t.normal_texname.empty() ? t.normal_texname : t.bump_texname);
  if (m.emissive_texture && m.emissive == Vec3::Zero()) m.emissive = Vec3::Ones();
  return m;
}

/// The numbers of an OBJ's v, vt and vn records, each a whole finite number, or an InputError
/// naming the line. tinyobjloader reads "nan", "inf" and "1e400" as 0 without a word: a silently
/// wrong vertex (issue: never a silent wrong answer).
void check_obj_numbers(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string line;
  long long vertices = 0;
  for (std::size_t number = 1; std::getline(in, line); ++number) {
    if (line.size() > 2 && line[0] == 'f' && (line[1] == ' ' || line[1] == '\t')) {
      // A face: at least three corners, each vertex index a whole number naming a vertex defined
      // before it (1-based, or negative counting back). tinyobjloader wrapped 99999999999 around.
      std::istringstream corners(line.substr(2));
      int count = 0;
      for (std::string corner; corners >> corner; ++count) {
        if (corner[0] == '#') break;
        const std::string first = corner.substr(0, corner.find('/'));
        char* end = nullptr;
        const long long i = std::strtoll(first.c_str(), &end, 10);
        if (first.empty() || *end != '\0' || i == 0 || i > vertices || -i > vertices)
          throw InputError(
              path.string(), "faces",
              fmt::format("line {}: a vertex index from 1 to {} (or -1 to -{}) expected, got '{}'", number,
                          vertices, vertices, first.substr(0, 40)));
      }
      if (count < 3)
        throw InputError(path.string(), "faces",
                         fmt::format("line {}: a face of at least 3 corners expected", number));
      continue;
    }
    if (line.size() > 1 && line[0] == 'v' && (line[1] == ' ' || line[1] == '\t')) ++vertices;
    const bool record = line.size() > 2 && line[0] == 'v' &&
                        (line[1] == ' ' || line[1] == '\t' ||
                         ((line[1] == 't' || line[1] == 'n') && (line[2] == ' ' || line[2] == '\t')));
    if (!record) continue;
    const char* at = line.c_str() + (line[1] == ' ' || line[1] == '\t' ? 1 : 2);
    while (true) {
      while (*at == ' ' || *at == '\t' || *at == '\r') ++at;
      if (*at == '\0' || *at == '#') break;
      char* end = nullptr;
      const double x = std::strtod(at, &end);  // 1e400 overflows to infinity; 1e-400 is 0
      const bool whole =
          end != at && (*end == '\0' || *end == ' ' || *end == '\t' || *end == '\r' || *end == '#');
      if (!whole || !std::isfinite(x)) {
        const char* stop = at;
        while (*stop && *stop != ' ' && *stop != '\t' && *stop != '\r') ++stop;
        throw InputError(path.string(), "vertices",
                         fmt::format("line {}: finite numbers expected, got '{}'", number,
                                     std::string(at, std::min<std::size_t>(40, std::size_t(stop - at)))));
      }
      at = end;
    }
  }
}

/// An OBJ by tinyobjloader: a part per object or group and material, its corners' (v, vt, vn)
/// triples as vertices (seams stay seams), vertex colours when the file has them.
Assembly read_obj(const std::filesystem::path& path) {
  // The material libraries are read as every input is: a regular file, never a FIFO or a device
  // (tinyobjloader would wait on one). A missing one is tinyobjloader's warning.
  {
    std::ifstream in(path, std::ios::binary);
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("mtllib", 0) != 0 || line.size() < 8 || (line[6] != ' ' && line[6] != '\t')) continue;
      std::istringstream names(line.substr(7));
      for (std::string name; names >> name;) {
        const std::filesystem::path lib = std::filesystem::path(name).is_absolute()
                                              ? std::filesystem::path(name)
                                              : path.parent_path() / name;
        std::error_code ec;
        if (std::filesystem::exists(lib, ec) || std::filesystem::is_symlink(lib, ec)) check_input_file(lib);
      }
    }
  }
  const std::string source = path.string();
  check_obj_numbers(path);
  tinyobj::ObjReaderConfig config;
  config.triangulate = true;
  config.vertex_color = true;
  config.mtl_search_path = path.parent_path().string();
  tinyobj::ObjReader reader;
  if (!reader.ParseFromFile(source, config)) {
    const std::string e = reader.Error();
    throw InputError(source, "file", "a readable OBJ expected (" + e.substr(0, e.find('\n')) + ")");
  }
  const tinyobj::attrib_t& at = reader.GetAttrib();
  Assembly out;
  out.metres_per_unit = 0;  // the file does not say
  std::map<std::string, int> loaded;
  std::vector<Material> materials;
  for (const auto& m : reader.GetMaterials())
    materials.push_back(mtl_material(m, path.parent_path(), out, loaded, source));
  const bool colors =
      !at.colors.empty() && std::any_of(at.colors.begin(), at.colors.end(), [](float c) { return c != 1; });
  std::map<std::string, int> names;
  const std::size_t nv = at.vertices.size() / 3, nt = at.texcoords.size() / 2, nn = at.normals.size() / 3;
  for (const tinyobj::shape_t& shape : reader.GetShapes()) {
    const tinyobj::mesh_t& mesh = shape.mesh;
    std::map<int, std::size_t> part_of;  // material id -> index in `parts`
    std::vector<Part> parts;
    std::vector<std::map<std::tuple<int, int, int>, int>> corner_of;
    const std::string shape_name = shape.name.empty() ? path.stem().string() : shape.name;
    for (std::size_t f = 0; f < mesh.num_face_vertices.size(); ++f) {
      if (mesh.num_face_vertices[f] != 3) continue;  // a line or point element
      const int mat = f < mesh.material_ids.size() ? mesh.material_ids[f] : -1;
      auto [it, fresh] = part_of.emplace(mat, parts.size());
      if (fresh) {
        Part p;
        p.path = {shape_name};
        if (mat >= 0 && std::size_t(mat) < materials.size()) p.material = materials[std::size_t(mat)];
        parts.push_back(std::move(p));
        corner_of.emplace_back();
      }
      Part& part = parts[it->second];
      std::array<int, 3> tri{};
      for (int k = 0; k < 3; ++k) {
        const tinyobj::index_t& c = mesh.indices[3 * f + std::size_t(k)];
        if (c.vertex_index < 0 || std::size_t(c.vertex_index) >= nv || c.texcoord_index >= int(nt) ||
            c.normal_index >= int(nn))
          throw InputError(
              source, "faces",
              fmt::format("face {} of '{}': vertex indices within the lists expected", f + 1, shape_name));
        auto [corner, added] =
            corner_of[it->second].emplace(std::make_tuple(c.vertex_index, c.texcoord_index, c.normal_index),
                                          int(part.mesh.positions.size()));
        if (added) {
          const auto v = std::size_t(c.vertex_index);
          part.mesh.positions.emplace_back(at.vertices[3 * v], at.vertices[3 * v + 1],
                                           at.vertices[3 * v + 2]);
          if (colors)
            part.mesh.colors.push_back({at.colors[3 * v], at.colors[3 * v + 1], at.colors[3 * v + 2], 1});
          const auto t = std::size_t(std::max(c.texcoord_index, 0));
          // OBJ's v runs up from the image's bottom; glTF's (and ours) down from its top.
          if (nt)
            part.mesh.uvs.emplace_back(c.texcoord_index < 0 ? 0.0 : at.texcoords[2 * t],
                                       c.texcoord_index < 0 ? 0.0 : 1 - at.texcoords[2 * t + 1]);
        }
        tri[std::size_t(k)] = corner->second;
      }
      part.mesh.triangles.push_back(tri);
    }
    for (Part& p : parts) {
      p.name = unique_part_name(shape_name, names);
      compute_vertex_normals(p.mesh);  // OBJ normals are optional and often wrong; area-weighted ones
      out.parts.push_back(std::move(p));
    }
  }
  return out;
}

/// A file of one mesh (OFF, PLY, STL) as an assembly: one part and material named after the file,
/// area-weighted normals, no unit of its own.
Assembly one_part_asset(const std::filesystem::path& path, TriangleMesh mesh) {
  Part part;
  part.name = path.stem().string();
  part.path = {part.name};
  part.material.name = part.name;
  part.mesh = std::move(mesh);
  compute_vertex_normals(part.mesh);
  Assembly a;
  a.metres_per_unit = 0;
  a.parts.push_back(std::move(part));
  return a;
}

/// An OFF file (mesh_check.cpp), with its UVs and vertex colours.
Assembly read_off_asset(const std::filesystem::path& path) {
  OffMesh off = read_off(path);
  if (off.degenerate > 0)
    logger().warn("{}: {} triangles with a repeated corner left out", path.string(), off.degenerate);
  return one_part_asset(path, std::move(off.mesh));
}

/// PLY or STL by OpenMesh, with its UVs and vertex colours.
Assembly read_openmesh(const std::filesystem::path& path) {
  const std::string source = path.string();
  const std::size_t triangles = check_openmesh_input(path);
  OMesh m;
  m.request_vertex_texcoords2D();
  m.request_vertex_colors();
  OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexTexCoord | OpenMesh::IO::Options::VertexColor;
  bool ok = false;
  {
    QuietOpenMesh quiet;
    ok = OpenMesh::IO::read_mesh(m, source, options);
  }
  if (!ok) throw InputError(source, "file", "a readable mesh expected (OpenMesh's reader failed)");
  if (m.n_faces() < triangles)  // the indices were checked: these are faces OpenMesh cannot hold
    logger().warn(
        "{}: {} of {} triangles dropped by OpenMesh (edges shared by more than two faces, or "
        "repeated corners)",
        source, triangles - m.n_faces(), triangles);
  const bool uvs = options.check(OpenMesh::IO::Options::VertexTexCoord);
  const bool colors = options.check(OpenMesh::IO::Options::VertexColor);
  TriangleMesh out;
  for (const auto vh : m.vertices()) {
    const auto p = m.point(vh);
    out.positions.emplace_back(p[0], p[1], p[2]);
    if (uvs) out.uvs.emplace_back(m.texcoord2D(vh)[0], m.texcoord2D(vh)[1]);
    if (colors) {
      const auto c = m.color(vh);
      out.colors.push_back(srgb_to_linear(c[0], c[1], c[2]));  // PLY colours are 8-bit sRGB
    }
  }
  for (const auto fh : m.faces()) {
    std::array<int, 3> t{};
    int k = 0;
    for (const auto vh : m.fv_range(fh)) t[std::size_t(k++)] = vh.idx();
    if (k == 3) out.triangles.push_back(t);
  }
  return one_part_asset(path, std::move(out));
}

// The one check of both readers: an existing regular file with a mesh file's extension.
void check_mesh_file(const std::filesystem::path& path) {
  check_input_file(path);
  if (!is_mesh_file(path))
    throw InputError(path.string(), "file", "a mesh file expected (.obj, .ply, .off, .stl, .gltf or .glb)");
}

}  // namespace

bool is_gltf_file(const std::filesystem::path& path) {
  return has_suffix(path, ".gltf") || has_suffix(path, ".glb");
}

bool is_mesh_file(const std::filesystem::path& path) {
  for (const char* ext : {".obj", ".ply", ".off", ".stl"})
    if (has_suffix(path, ext)) return true;
  return is_gltf_file(path);
}

TriangleMesh read_mesh_soup(const std::filesystem::path& path) {
  const std::string source = path.string();
  check_mesh_file(path);
  TriangleMesh out;
  if (is_gltf_file(path)) {
    TriangleMesh m = read_mesh(path);
    out.positions = std::move(m.positions);
    out.triangles = std::move(m.triangles);
  } else if (has_suffix(path, ".off")) {
    OffMesh off = read_off(path);
    out.positions = std::move(off.mesh.positions);
    out.triangles = std::move(off.mesh.triangles);
  } else {
    // The checks of read_mesh_asset's readers: CGAL's readers take NaN, wrapped indices and faces
    // of two corners as they come.
    if (has_suffix(path, ".obj"))
      check_obj_numbers(path);
    else
      check_openmesh_input(path);
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    bool ok = false;
    {
      QuietCerr quiet;
      ok = CGAL::IO::read_polygon_soup(source, points, polygons);
    }
    if (!ok) throw InputError(source, "file", "a readable mesh expected (the reader failed)");
    for (const Point& p : points) {
      out.positions.emplace_back(p.x(), p.y(), p.z());
      if (!out.positions.back().allFinite())
        throw InputError(source, "vertices", "finite coordinates expected");
    }
    for (const auto& poly : polygons) {
      if (poly.size() < 3) throw InputError(source, "faces", "faces of at least 3 corners expected");
      for (std::size_t v : poly)
        if (v >= points.size())
          throw InputError(source, "faces", "vertex indices within the vertex list expected");
      for (std::size_t i = 1; i + 1 < poly.size(); ++i)  // fan: the soup repair handles the rest
        out.triangles.push_back({int(poly[0]), int(poly[i]), int(poly[i + 1])});
    }
  }
  if (out.triangles.empty()) throw InputError(source, "faces", "a mesh with triangles expected");
  return out;
}

Assembly read_mesh_asset(const std::filesystem::path& path) {
  const std::string source = path.string();
  check_mesh_file(path);
  Assembly a = is_gltf_file(path)         ? read_gltf(path)
               : has_suffix(path, ".obj") ? read_obj(path)
               : has_suffix(path, ".off") ? read_off_asset(path)
                                          : read_openmesh(path);
  std::size_t triangles = 0;
  for (const Part& p : a.parts) {
    triangles += p.mesh.triangles.size();
    for (const Vec3& v : p.mesh.positions)
      if (!v.allFinite()) throw InputError(source, "vertices", "finite coordinates expected");
  }
  if (triangles == 0) throw InputError(source, "faces", "a mesh with triangles expected");
  // OBJ, PLY, OFF and STL carry no camera: they took the default one at (0, 0, 800), and a liver
  // in CT coordinates sat in a corner of its still.
  if (!is_gltf_file(path)) frame_from_z(a);
  return a;
}

TriangleMesh read_mesh(const std::filesystem::path& path) {
  TriangleMesh out;
  for (const Part& part : read_mesh_asset(path).parts) out.append(part.mesh);
  return out;
}

}  // namespace serpentine
