// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The whole job of `run` and `demo`: curve, tubes, glTF/GLB, OBJ/MTL, still, SVG and report,
// all written together or not at all.
#include <filesystem>
#include <string>

#include "serpentine/model/scene.h"

namespace serpentine::cli {

/// Runs `scene` and writes DIR/<base>.gltf (+ .bin), .glb, .obj (+ .mtl), .png, path.svg and
/// report.json, as the scene's `output` block asks.
void run_scene(const Scene& scene, const std::filesystem::path& dir, const std::string& base);

/// The built-in demo scene (samples/demo_coax.json, compiled in).
const char* demo_scene_text();

}  // namespace serpentine::cli
