// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// A scene assembly: named parts (mesh + material), named polylines and the camera. What the
/// exporters write, what the renderer reads back, and what crosses from the model stage.

#include <string>
#include <vector>

#include "serpentine/core/camera.h"
#include "serpentine/core/mesh.h"

namespace serpentine {

/// One named part of the illustration: a section's layer, a cap, the context.
struct Part {
  std::string name;  ///< unique in the assembly, e.g. "section_2/shield"
  TriangleMesh mesh;
  Material material;  ///< its textures index the assembly's
  /// The names of the nodes (glTF) or the object and group (OBJ) it sits under in the file it came
  /// from, outermost first, its own last: what `structure.node` picks by. Empty for generated parts.
  std::vector<std::string> path;
};

/// A named polyline, e.g. the snaking curve itself.
struct Line {
  std::string name;
  Polyline3 points;
  Material material;
};

/// Everything one illustration consists of, in one unit of length.
struct Assembly {
  std::vector<Part> parts;
  std::vector<Line> lines;
  Camera camera;
  ImageSize image;
  std::vector<Texture> textures;   ///< the images the parts' materials sample
  double metres_per_unit = 0.001;  ///< scene units are millimetres unless said otherwise
  /// Written files turn the camera's up to +Y (glTF's up; `output.up` "camera"), or keep the
  /// scene's axes ("scene").
  bool up_from_camera = true;

  /// Adds `part`, whose material indexes `from` (another assembly's textures), with the textures it
  /// uses: each stored once (equal bytes are one texture), the material's indices remapped.
  void add_part(Part part, const std::vector<Texture>& from);
  /// `textures` index `i`, or the index of an equal texture already held.
  int add_texture(const Texture& texture);

  std::size_t triangle_count() const;
  std::size_t vertex_count() const;
  /// Axis-aligned bounds of every part: {min, max}.
  std::pair<Vec3, Vec3> bounds() const;
};

}  // namespace serpentine
