// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The checks a PLY or STL file gets before OpenMesh reads it, and the OFF reader (private to the io
// target).

#include <cstddef>
#include <filesystem>

#include "serpentine/core/mesh.h"

namespace serpentine {

/// Holds a PLY's or binary STL's counts to the file's size and its face indices to its
/// vertex count, in one pass over the bytes (mesh_check.cpp).
/// @return the triangles its faces make (0 when the format does not say: ASCII STL)
/// @throw InputError (`<path>: <field>: ...`) naming the element, row or face
std::size_t check_openmesh_input(const std::filesystem::path& path);

/// An OFF file as read: positions, the colours of a COFF (linear, every vertex or none), the texture
/// coordinates of an STOFF, and the faces cut into fans.
struct OffMesh {
  TriangleMesh mesh;
  std::size_t degenerate = 0;  ///< fan triangles with a repeated corner, left out
};

/// Reads an ASCII OFF ([ST][C][N]OFF) with the checks of check_openmesh_input: every count held to
/// the file's size, every index to the vertex count, every number finite; a face's colour ignored.
/// @throw InputError (`<path>: <field>: ...`) naming the vertex or face
OffMesh read_off(const std::filesystem::path& path);

}  // namespace serpentine
