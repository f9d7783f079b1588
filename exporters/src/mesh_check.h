// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The checks a PLY, OFF or STL file gets before OpenMesh reads it (private to the io target).

#include <cstddef>
#include <filesystem>

namespace serpentine {

/// Holds a PLY's, OFF's or binary STL's counts to the file's size and its face indices to its
/// vertex count, in one pass over the bytes (mesh_check.cpp).
/// @return the triangles its faces make (0 when the format does not say: ASCII STL, binary OFF)
/// @throw InputError (`<path>: <field>: ...`) naming the element, row or face
std::size_t check_openmesh_input(const std::filesystem::path& path);

}  // namespace serpentine
