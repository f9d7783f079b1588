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
  Material material;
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
  double metres_per_unit = 0.001;  ///< scene units are millimetres unless said otherwise

  std::size_t triangle_count() const;
  std::size_t vertex_count() const;
  /// Axis-aligned bounds of every part: {min, max}.
  std::pair<Vec3, Vec3> bounds() const;
};

}  // namespace serpentine
