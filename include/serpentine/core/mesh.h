// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The triangle mesh that crosses stages, and the checks every generated mesh must pass.

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "serpentine/core/geometry.h"

namespace serpentine {

/// An indexed triangle mesh with per-vertex normals and texture coordinates.
struct TriangleMesh {
  std::vector<Vec3> positions;                ///< #V, world units
  std::vector<Vec3> normals;                  ///< #V unit normals (may be empty)
  std::vector<Vec2> uvs;                      ///< #V texture coordinates (may be empty)
  std::vector<std::array<int, 3>> triangles;  ///< #F, counter-clockwise seen from outside

  /// Appends `other`, offsetting its indices.
  void append(const TriangleMesh& other);
};

/// An RGBA colour, linear, components in [0, 1].
struct Color {
  double r = 0.8, g = 0.8, b = 0.8, a = 1.0;
};

/// An sRGB colour (components in [0, 1], as colour pickers and label tables give them) as linear.
Color srgb_to_linear(double r, double g, double b);

/// "#rrggbb" (sRGB, as colour pickers show it) as a linear colour; nullopt when `text` is not of that form.
std::optional<Color> parse_hex_color(const std::string& text);

/// The section colours, sRGB "#rrggbb": path.svg's ribbons and the plain tubes of `run` share them.
const std::array<const char*, 6>& section_palette();

/// PBR metallic-roughness material (glTF's core model).
struct Material {
  std::string name;
  Color base_color;
  double metallic = 0.0;
  double roughness = 0.6;
};

/// Topological facts of a mesh, by welding vertices at equal positions (texture seams and flat-shaded
/// caps duplicate vertices; welding recovers the surface).
struct MeshTopology {
  int vertices = 0;  ///< welded vertex count
  int edges = 0;
  int faces = 0;
  int boundary_edges = 0;        ///< edges with one triangle
  int non_manifold_edges = 0;    ///< edges with three or more triangles
  int inconsistent_edges = 0;    ///< edges whose two triangles traverse it the same way
  int degenerate_triangles = 0;  ///< zero-area or repeated-vertex triangles
  int euler_characteristic() const { return vertices - edges + faces; }
  /// Closed, 2-manifold, consistently oriented, with no degenerate triangles.
  bool watertight() const {
    return boundary_edges == 0 && non_manifold_edges == 0 && inconsistent_edges == 0 &&
           degenerate_triangles == 0;
  }
};

/// Welds and inspects `mesh`. @param weld_tolerance positions closer than this are one vertex
MeshTopology inspect_topology(const TriangleMesh& mesh, double weld_tolerance = 1e-9);

/// Signed enclosed volume (divergence theorem); positive for outward-facing closed meshes.
double signed_volume(const TriangleMesh& mesh);

/// Axis-aligned bounds of the positions: {min, max}.
std::pair<Vec3, Vec3> bounds(const TriangleMesh& mesh);

/// Sets `mesh.normals` to the area-weighted normals of the faces around each vertex (+z where a
/// vertex has no face of positive area).
void compute_vertex_normals(TriangleMesh& mesh);

}  // namespace serpentine
