// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Wavefront OBJ + MTL: the parts of an assembly as objects with their materials, lines as `l`.

#include <string>
#include <vector>

#include "serpentine/core/assembly.h"

namespace serpentine {

/// An .obj and the .mtl it refers to.
struct ObjFiles {
  std::string obj, mtl;
};

/// One `o` per part (v, vt, vn, f v/vt/vn) and per line (`l`), `usemtl` per part; positions in
/// metres like the glTF, vertex colours after the position when a part has them. MTL: Kd (linear
/// base colour), Pr (roughness), Pm (metallic), d, Ke, and map_Kd, map_Ke, norm/map_Bump naming the
/// texture files beside it. @param mtl_name the .mtl's file name, as the .obj refers to it
/// @param texture_files the texture files, one per texture (texture_file_names in gltf.h)
ObjFiles write_obj(const Assembly& assembly, const std::string& mtl_name,
                   const std::vector<std::string>& texture_files);

}  // namespace serpentine
