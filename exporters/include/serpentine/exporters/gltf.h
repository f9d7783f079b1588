// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// glTF 2.0 (.gltf + .bin, and .glb) written and read with tinygltf. Files are in metres: scene
/// units are scaled by `Assembly::metres_per_unit` on export.

#include <Eigen/Geometry>
#include <filesystem>
#include <string>
#include <vector>

#include "serpentine/core/assembly.h"

namespace serpentine {

/// A .gltf document and the .bin it refers to.
struct GltfFiles {
  std::string json;  ///< the .gltf text
  std::string bin;   ///< the .bin bytes
};

/// The file names of the assembly's textures when written beside a model named `stem`:
/// `<stem>_<texture name>.png` (or .jpg), unique, with only safe characters. The .gltf and the .obj
/// refer to the same files.
std::vector<std::string> texture_file_names(const Assembly& assembly, const std::string& stem);

/// The rotation the written root node applies when `Assembly::up_from_camera`: the least one that
/// turns the camera's up vector (the scene's up) to glTF's +Y.
Eigen::Quaterniond up_rotation(const Camera& camera);

/// One node and mesh per part (triangles with normals, every TEXCOORD set and COLOR_0), one per line
/// (LINE_STRIP), a PBR material per distinct material (factors, textures and their samplers, alpha
/// mode, double-sidedness), the camera as a perspective glTF camera with the still's three lights
/// (KHR_lights_punctual) as its children, all under a root node `serpentine`, which turns the
/// scene's up to +Y (up_rotation) unless `Assembly::up_from_camera` is false. @param bin_name the .bin's file
/// name, as the .gltf refers to it
/// @param texture_files the texture files beside it, one per texture (texture_file_names)
GltfFiles write_gltf(const Assembly& assembly, const std::string& bin_name,
                     const std::vector<std::string>& texture_files);

/// The same model as one binary .glb, its textures inside.
std::string write_glb(const Assembly& assembly);

/// Reads a .gltf (external or embedded buffers) or .glb: every triangle primitive of every node in
/// the default scene as a part in world space (named after its node, Blender's ".001" when a name
/// repeats; `Part::path` its node names), with its material, textures (the images' encoded bytes),
/// every TEXCOORD set and COLOR_0; every line strip as a line; the first perspective camera (if any);
/// in metres (`metres_per_unit` = 1). Image size: the camera's aspect ratio at 960 pixels high.
/// @throw InputError (`<file>: glTF: ...`) for a file tinygltf cannot load or that has no triangles
Assembly read_gltf(const std::filesystem::path& path);

/// read_gltf on bytes already in memory (a .glb, or a .gltf whose buffers are embedded or lie in
/// `base_dir`). @param source names the bytes in errors
Assembly read_gltf_bytes(const std::string& bytes, const std::string& source,
                         const std::string& base_dir = "");

}  // namespace serpentine
