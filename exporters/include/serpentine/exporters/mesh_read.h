// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Mesh files read (the io target's readers; docs/architecture.md): the stages take a TriangleMesh,
/// never a path.

#include <filesystem>

#include "serpentine/core/assembly.h"
#include "serpentine/core/mesh.h"

namespace serpentine {

/// Whether a file name is a mesh file these readers take (by its extension, ignoring case).
bool is_mesh_file(const std::filesystem::path& path);
/// Whether it is a glTF file (.gltf or .glb, ignoring case): in metres by its specification.
bool is_gltf_file(const std::filesystem::path& path);

/// A mesh file as it came, faces triangulated, in the file's own unit:
/// - glTF/GLB: a part per node and primitive, in world placement, with materials, textures, every
///   TEXCOORD set and vertex colours (read_gltf); `metres_per_unit` 1.
/// - OBJ (tinyobjloader): a part per object or group and material, with the MTL's materials and the
///   textures they name (PNG or JPEG, found beside the MTL), UVs and vertex colours.
/// - PLY, OFF, STL (OpenMesh): one part named after the file, with UVs and vertex colours.
/// OBJ, PLY, OFF and STL do not say their unit: `metres_per_unit` 0. Seams stay as the file has
/// them (two vertices at one position); the readers' own messages never reach stderr.
/// @throw InputError naming the file (unreadable, no triangles, coordinates not finite, indices out of range)
Assembly read_mesh_asset(const std::filesystem::path& path);

/// Every part of read_mesh_asset as one mesh (normals, UVs and colours kept, one per vertex).
/// @throw InputError naming the file
TriangleMesh read_mesh(const std::filesystem::path& path);

/// Every face of a mesh file as it is (OBJ, PLY, OFF, STL as CGAL's polygon soup, fanned into
/// triangles; glTF/GLB as read_mesh), positions only: what the skeleton's repair starts from,
/// without a reader dropping non-manifold faces first.
/// @throw InputError naming the file
TriangleMesh read_mesh_soup(const std::filesystem::path& path);

}  // namespace serpentine
