// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The glTF document's checks before tinygltf reads it (private to the io target).

#include <string>

namespace serpentine {

/// Checks a .gltf's JSON or a .glb's header and JSON chunk against the glTF 2.0 schema's types for
/// the properties the reader uses, the required extensions against what it supports, and the JSON's
/// nesting depth (gltf_check.cpp).
/// @throw InputError (`<source>: glTF <json pointer>: ...`)
void check_gltf_document(const std::string& bytes, const std::string& source);

}  // namespace serpentine
