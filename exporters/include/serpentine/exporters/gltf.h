// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// glTF 2.0 (.gltf + .bin, and .glb) written and read with tinygltf. Files are in metres: scene
/// units are scaled by `Assembly::metres_per_unit` on export.

#include <filesystem>
#include <string>

#include "serpentine/core/assembly.h"

namespace serpentine {

/// A .gltf document and the .bin it refers to.
struct GltfFiles {
  std::string json;  ///< the .gltf text
  std::string bin;   ///< the .bin bytes
};

/// One node and mesh per part (triangles with normals and TEXCOORD_0), one per line (LINE_STRIP),
/// a PBR material per distinct material name, and the camera as a perspective glTF camera, all
/// under a root node `serpentine`. @param bin_name the .bin's file name, as the .gltf refers to it
GltfFiles write_gltf(const Assembly& assembly, const std::string& bin_name);

/// The same model as one binary .glb.
std::string write_glb(const Assembly& assembly);

/// Reads a .gltf (external or embedded buffers) or .glb: every triangle primitive of every node in
/// the default scene as a part in world space, every line strip as a line, the first camera (if any),
/// in metres (`metres_per_unit` = 1). Image size: the camera's aspect ratio at 960 pixels high.
/// @throw InputError (`<file>: glTF: ...`) for a file tinygltf cannot load or that has no triangles
Assembly read_gltf(const std::filesystem::path& path);

/// read_gltf on bytes already in memory (a .glb, or a .gltf whose buffers are embedded or lie in
/// `base_dir`). @param source names the bytes in errors
Assembly read_gltf_bytes(const std::string& bytes, const std::string& source,
                         const std::string& base_dir = "");

}  // namespace serpentine
