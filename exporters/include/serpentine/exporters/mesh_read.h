// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Mesh files read (the io target's readers; docs/architecture.md): the stages take a TriangleMesh,
/// never a path.

#include <filesystem>

#include "serpentine/core/mesh.h"

namespace serpentine {

/// Whether a file name is a mesh file these readers take (by its extension, ignoring case).
bool is_mesh_file(const std::filesystem::path& path);
/// Whether it is a glTF file (.gltf or .glb, ignoring case): in metres by its specification.
bool is_gltf_file(const std::filesystem::path& path);

/// A triangle mesh with its UVs and normals: OBJ, PLY, OFF or STL by OpenMesh, glTF or GLB (all
/// meshes of the file, in world placement). Faces are triangulated.
/// @throw InputError naming the file
TriangleMesh read_mesh(const std::filesystem::path& path);

/// Every face of a mesh file as it is (OBJ, PLY, OFF, STL as CGAL's polygon soup, fanned into
/// triangles; glTF/GLB as read_mesh), positions only: what the skeleton's repair starts from,
/// without a reader dropping non-manifold faces first.
/// @throw InputError naming the file
TriangleMesh read_mesh_soup(const std::filesystem::path& path);

}  // namespace serpentine
