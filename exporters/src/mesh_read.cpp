// SPDX-License-Identifier: GPL-3.0-or-later
// Mesh files read: OBJ, PLY, OFF and STL by OpenMesh (with UVs) or as CGAL's polygon soup (every
// face kept, for the skeleton's repair), glTF and GLB by our glTF reader.
//
// GCC 12 warns of a maybe-uninitialized VectorT inside OpenMesh's property vectors, instantiated
// here; a false positive (the values are copied from constructed ones), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include "serpentine/exporters/mesh_read.h"

#include <CGAL/IO/polygon_soup_io.h>
#include <CGAL/Simple_cartesian.h>

#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>
#include <array>
#include <iostream>
#include <sstream>

#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/volume/volume.h"

namespace serpentine {
namespace {

using Point = CGAL::Simple_cartesian<double>::Point_3;

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::TexCoord2D);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// CGAL's readers print their complaints to std::cerr; our errors say what matters.
struct QuietCerr {
  std::ostringstream sink;
  std::streambuf* old = std::cerr.rdbuf(sink.rdbuf());
  ~QuietCerr() { std::cerr.rdbuf(old); }
};

// Every triangle part of a glTF file as one mesh, in world placement (metres); a part without UVs
// gets zeros, so the UVs stay one per vertex.
TriangleMesh gltf_mesh(const std::filesystem::path& path) {
  TriangleMesh out;
  for (const Part& part : read_gltf(path).parts) {
    TriangleMesh m = part.mesh;
    if (m.uvs.size() != m.positions.size()) m.uvs.assign(m.positions.size(), Vec2(0, 0));
    out.append(m);
  }
  return out;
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
    TriangleMesh m = gltf_mesh(path);
    out.positions = std::move(m.positions);
    out.triangles = std::move(m.triangles);
  } else {
    std::vector<Point> points;
    std::vector<std::vector<std::size_t>> polygons;
    bool ok = false;
    {
      QuietCerr quiet;
      ok = CGAL::IO::read_polygon_soup(source, points, polygons);
    }
    if (!ok) throw InputError(source, "file", "a readable mesh expected (the reader failed)");
    for (const Point& p : points) out.positions.emplace_back(p.x(), p.y(), p.z());
    for (const auto& poly : polygons) {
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

TriangleMesh read_mesh(const std::filesystem::path& path) {
  const std::string source = path.string();
  check_mesh_file(path);
  TriangleMesh out;
  if (is_gltf_file(path)) {
    out = gltf_mesh(path);
  } else {
    OMesh m;
    m.request_vertex_texcoords2D();
    OpenMesh::IO::Options options = OpenMesh::IO::Options::VertexTexCoord;
    if (!OpenMesh::IO::read_mesh(m, source, options))
      throw InputError(source, "file", "a readable mesh expected (OpenMesh's reader failed)");
    const bool uvs = options.check(OpenMesh::IO::Options::VertexTexCoord);
    for (const auto vh : m.vertices()) {
      const auto p = m.point(vh);
      out.positions.emplace_back(p[0], p[1], p[2]);
      if (uvs) out.uvs.emplace_back(m.texcoord2D(vh)[0], m.texcoord2D(vh)[1]);
    }
    for (const auto fh : m.faces()) {
      std::array<int, 3> t{};
      int k = 0;
      for (const auto vh : m.fv_range(fh)) t[std::size_t(k++)] = vh.idx();
      if (k == 3) out.triangles.push_back(t);
    }
  }
  if (out.triangles.empty()) throw InputError(source, "faces", "a mesh with triangles expected");
  for (const Vec3& p : out.positions)
    if (!p.allFinite()) throw InputError(source, "vertices", "finite coordinates expected");
  compute_vertex_normals(out);
  return out;
}

}  // namespace serpentine
