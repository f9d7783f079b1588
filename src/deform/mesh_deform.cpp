// SPDX-License-Identifier: GPL-3.0-or-later
// The sweep deformation of mesh vertices, and meshes read with their UVs.
//
// GCC 12 warns of a maybe-uninitialized VectorT inside OpenMesh's property vectors, instantiated
// here; a false positive (the values are copied from constructed ones), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <tbb/parallel_for.h>
#include <OpenMesh/Core/IO/MeshIO.hh>
#include <OpenMesh/Core/Mesh/TriMesh_ArrayKernelT.hh>

#include <Eigen/Geometry>

#include "serpentine/core/error.h"
#include "serpentine/deform/deform.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/volume/volume.h"

namespace serpentine {
namespace {

struct Traits : OpenMesh::DefaultTraits {
  using Point = OpenMesh::Vec3d;
  using Normal = OpenMesh::Vec3d;
  VertexAttributes(OpenMesh::Attributes::Normal | OpenMesh::Attributes::TexCoord2D);
};
using OMesh = OpenMesh::TriMesh_ArrayKernelT<Traits>;

// Area-weighted vertex normals of the faces as they are now.
void recompute_normals(TriangleMesh& mesh) {
  mesh.normals.assign(mesh.positions.size(), Vec3::Zero());
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.positions[std::size_t(t[0])];
    const Vec3 n = (mesh.positions[std::size_t(t[1])] - a).cross(mesh.positions[std::size_t(t[2])] - a);
    for (int v : t) mesh.normals[std::size_t(v)] += n;
  }
  for (Vec3& n : mesh.normals) n = n.norm() > 0 ? Vec3(n.normalized()) : Vec3(0, 0, 1);
}

}  // namespace

TriangleMesh deform_vertices(const TriangleMesh& mesh, const SweepMap& map) {
  TriangleMesh out = mesh;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.positions.size(), 1024), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      out.positions[v] = map.forward(mesh.positions[v]);
  });
  recompute_normals(out);
  return out;
}

TriangleMesh read_mesh_with_attributes(const std::filesystem::path& path) {
  const std::string source = path.string();
  if (!std::filesystem::is_regular_file(path))
    throw InputError(source, "file", "an existing mesh file expected");
  TriangleMesh out;
  if (has_suffix(source, ".gltf") || has_suffix(source, ".glb")) {
    for (const Part& part : read_gltf(path).parts) {
      TriangleMesh m = part.mesh;
      if (m.uvs.size() != m.positions.size()) m.uvs.assign(m.positions.size(), Vec2(0, 0));
      if (!out.positions.empty() && out.uvs.size() != out.positions.size()) out.uvs.clear();
      out.append(m);
    }
  } else {
    if (!has_suffix(source, ".obj") && !has_suffix(source, ".ply") && !has_suffix(source, ".off") &&
        !has_suffix(source, ".stl"))
      throw InputError(source, "file", "a mesh file expected (.obj, .ply, .off, .stl, .gltf or .glb)");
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
  recompute_normals(out);
  return out;
}

}  // namespace serpentine
