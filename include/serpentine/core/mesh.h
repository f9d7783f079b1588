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

/// An RGBA colour, linear, components in [0, 1].
struct Color {
  double r = 0.8, g = 0.8, b = 0.8, a = 1.0;
};

/// An indexed triangle mesh with per-vertex attributes. A texture seam or a hard edge is two
/// vertices at one position (as in glTF): the attributes are per corner, the surface is welded
/// where it is needed (inspect_topology, weld_by_position).
struct TriangleMesh {
  std::vector<Vec3> positions;                ///< #V, world units
  std::vector<Vec3> normals;                  ///< #V unit normals (may be empty)
  std::vector<Vec2> uvs;                      ///< #V texture coordinates, glTF's TEXCOORD_0 (may be empty)
  std::vector<std::vector<Vec2>> more_uvs;    ///< TEXCOORD_1, _2, ...: each #V
  std::vector<Color> colors;                  ///< #V vertex colours, glTF's COLOR_0 (may be empty)
  std::vector<std::array<int, 3>> triangles;  ///< #F, counter-clockwise seen from outside

  /// Appends `other`, offsetting its indices. An attribute one side lacks is filled with zeros
  /// (white for colours) so every attribute stays one per vertex.
  void append(const TriangleMesh& other);
  /// Keeps the vertices `keep` lists (in that order) and the triangles whose corners are all kept.
  TriangleMesh subset(const std::vector<int>& keep) const;
};

/// An sRGB colour (components in [0, 1], as colour pickers and label tables give them) as linear.
Color srgb_to_linear(double r, double g, double b);

/// "#rrggbb" (sRGB, as colour pickers show it) as a linear colour; nullopt when `text` is not of that form.
std::optional<Color> parse_hex_color(const std::string& text);

/// The section colours, sRGB "#rrggbb": path.svg's ribbons and the plain tubes of `run` share them.
const std::array<const char*, 6>& section_palette();

/// An image a material samples: the encoded file (PNG or JPEG) as it came, never re-encoded.
struct Texture {
  std::string name;       ///< the image's name (file stem or glTF name), for the files written beside
  std::string mime_type;  ///< "image/png" or "image/jpeg"
  std::string bytes;      ///< the encoded image
};

/// How a material samples one of the assembly's textures (glTF's textureInfo and sampler).
struct TextureRef {
  int texture = -1;                      ///< index into Assembly::textures; -1: none
  int texcoord = 0;                      ///< which UV set: 0 is TriangleMesh::uvs, k > 0 is more_uvs[k - 1]
  double scale = 1;                      ///< the normal map's scale, the occlusion map's strength
  int mag_filter = -1, min_filter = -1;  ///< glTF sampler filters (-1: unset)
  int wrap_s = 10497, wrap_t = 10497;    ///< glTF sampler wrap modes (10497: REPEAT)
  explicit operator bool() const { return texture >= 0; }
};

/// glTF's alpha modes.
enum class AlphaMode { opaque, mask, blend };

/// PBR metallic-roughness material (glTF's core model), with its textures.
struct Material {
  std::string name;
  Color base_color;
  double metallic = 0.0;
  double roughness = 0.6;
  Vec3 emissive = Vec3::Zero();         ///< linear
  std::optional<AlphaMode> alpha_mode;  ///< unset: blend when base_color.a < 1, else opaque
  double alpha_cutoff = 0.5;            ///< for AlphaMode::mask
  bool double_sided = false;
  TextureRef base_color_texture, metallic_roughness_texture, normal_texture, occlusion_texture,
      emissive_texture;

  AlphaMode alpha() const {
    return alpha_mode ? *alpha_mode : base_color.a < 1 ? AlphaMode::blend : AlphaMode::opaque;
  }
  /// Every texture reference, for code that visits them all (remapping, writing).
  std::array<TextureRef*, 5> textures() {
    return {&base_color_texture, &metallic_roughness_texture, &normal_texture, &occlusion_texture,
            &emissive_texture};
  }
  std::array<const TextureRef*, 5> textures() const {
    return {&base_color_texture, &metallic_roughness_texture, &normal_texture, &occlusion_texture,
            &emissive_texture};
  }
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
  int degenerate_triangles = 0;  ///< zero-area or repeated-vertex triangles (zero-area ones keep their edges)
  int euler_characteristic() const { return vertices - edges + faces; }
  /// Closed, 2-manifold and consistently oriented, zero-area triangles allowed.
  bool closed_manifold() const {
    return boundary_edges == 0 && non_manifold_edges == 0 && inconsistent_edges == 0;
  }
  /// Closed, 2-manifold, consistently oriented, with no degenerate triangles.
  bool watertight() const { return closed_manifold() && degenerate_triangles == 0; }
};

/// Welds and inspects `mesh`. @param weld_tolerance positions closer than this are one vertex
MeshTopology inspect_topology(const TriangleMesh& mesh, double weld_tolerance = 1e-9);

/// For each vertex, its welded vertex: ids 0, 1, ... in order of first appearance, equal for vertices
/// within `tolerance` of each other. Seams and hard edges become one vertex; attributes are ignored.
std::vector<int> weld_by_position(const TriangleMesh& mesh, double tolerance = 1e-9);
/// The same welding of bare positions, as each one's root: the first position of its welded
/// vertex (itself when it is the first). Where few are welded (seams), work on the exceptions only.
std::vector<int> weld_roots(const std::vector<Vec3>& positions, double tolerance = 1e-9);

/// The mesh welded: positions only, each welded vertex once, triangles reindexed (degenerate ones
/// dropped). What a skeleton or a level set wants from a seamed mesh.
TriangleMesh welded(const TriangleMesh& mesh, double tolerance = 1e-9);

/// The connected components of the welded surface: a component index per vertex of `mesh`, and
/// the count. Components are numbered by decreasing triangle count (0 is the largest).
std::pair<std::vector<int>, int> connected_components(const TriangleMesh& mesh, double tolerance = 1e-9);

/// The total area of the triangles.
double surface_area(const TriangleMesh& mesh);

/// Signed enclosed volume (divergence theorem); positive for outward-facing closed meshes.
double signed_volume(const TriangleMesh& mesh);

/// Axis-aligned bounds of the positions: {min, max}.
std::pair<Vec3, Vec3> bounds(const TriangleMesh& mesh);

/// Sets `mesh.normals` to the area-weighted normals of the faces around each vertex (+z where a
/// vertex has no face of positive area).
void compute_vertex_normals(TriangleMesh& mesh);

}  // namespace serpentine
