// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Wavefront OBJ + MTL: the parts of an assembly as objects with their materials, lines as `l`.

#include <string>

#include "serpentine/core/assembly.h"

namespace serpentine {

/// An .obj and the .mtl it refers to.
struct ObjFiles {
  std::string obj, mtl;
};

/// One `o` per part (v, vt, vn, f v/vt/vn) and per line (`l`), `usemtl` per part; positions in
/// metres like the glTF. MTL: Kd (linear base colour), Pr (roughness), Pm (metallic), d.
/// @param mtl_name the .mtl's file name, as the .obj refers to it
ObjFiles write_obj(const Assembly& assembly, const std::string& mtl_name);

}  // namespace serpentine
