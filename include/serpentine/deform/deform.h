// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The sweep deformation (thesis section 4.1.5) two ways: on a VDB level set by inverse mapping,
/// and on mesh vertices by the forward map; and how far apart two deformed surfaces are.

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <optional>
#include <utility>

#include "serpentine/core/mesh.h"
#include "serpentine/deform/sweep.h"
#include "serpentine/volume/level_set.h"

namespace serpentine {

/// Which output voxels the grid deformation visits, and what it keeps.
struct GridDeformOptions {
  double reach = 0;             ///< visit voxels within this distance of the target curve (world units)
  double s_min = 0, s_max = 0;  ///< and within this target arc-length range
  /// Keep only target arc lengths in [first, second]: the section's flat cut faces.
  std::optional<std::pair<double, double>> clip;
  double half_width = 3;  ///< of the rebuilt narrow band, voxels
  /// The visited voxels reach at least half_width + 1 voxels beyond the zero crossing everywhere,
  /// in space (grid_options_for's four, past the ends widened for the bends there; not once
  /// s_min, s_max or reach is moved in): they are the band, swept in place, instead of a band
  /// dilated from the crossings (docs/volumes.md, "Level sets").
  bool covers_band = false;
};

/// What the grid deformation did.
struct GridDeformStats {
  std::size_t leaves = 0;      ///< 8³ leaf nodes visited
  std::size_t voxels = 0;      ///< output voxels sampled (within reach)
  double sample_seconds = 0;   ///< the inverse mapping and sampling
  double rebuild_seconds = 0;  ///< the narrow-band rebuild
};

/// A signed value (negative inside, world units) of a target's local coordinates (s, x, y); one is
/// made per task, so it may keep state.
using LocalField = std::function<double(const Vec3& local)>;

/// The narrow-band level set of `make_field()`'s zero crossing along `target`: every voxel (cubic,
/// `voxel_size`) within options.reach of the target over [s_min, s_max] takes its value, cut by
/// options.clip, then the band is rebuilt. Multi-threaded over leaf nodes; the ground the grid and
/// image sweeps share. @param half_width the band the values are clamped to, in voxels
LevelSet sweep_level_set(const SweepCurve& target, const std::function<LocalField()>& make_field,
                         double voxel_size, double half_width, const GridDeformOptions& options,
                         GridDeformStats* stats = nullptr);

/// The options that visit everything the structure of `profile` can map to, with a band to spare.
GridDeformOptions grid_options_for(const SweepMap& map, const RadialProfile& profile, double voxel_size);

/// Deforms `source` along `map` by inverse mapping: every output voxel near the target curve (on
/// cubic voxels of the source's size) finds its frame coordinates on the target, maps them back to
/// the skeleton's frame and samples the source trilinearly. The result is rebuilt into a valid
/// narrow-band level set. Multi-threaded over leaf nodes.
LevelSet deform_level_set(const LevelSet& source, const SweepMap& map, const GridDeformOptions& options,
                          GridDeformStats* stats = nullptr);

/// How a vertex that is not simply swept is carried: with the skeleton's frame at source arc length
/// `s` (SweepMap::rigid), by `weight`: 1 rigidly (a separate component, a side branch), between 0
/// and 1 blended with the sweep (where a side branch joins the part that bends): rigidly with the
/// frame at the arc length that far from the point's own (where the rigid motion is the sweep) to
/// `s`.
struct Anchor {
  double s = std::numeric_limits<double>::quiet_NaN();  ///< NaN: swept
  double weight = 1;
  bool swept() const { return std::isnan(s) || weight <= 0; }
  bool rigid() const { return !swept() && weight >= 1; }
  /// The arc length whose frame carries a point whose own is `own`: `own` when swept, `s` when
  /// rigid, and that far between them when blended.
  double arc(double own) const { return swept() ? own : rigid() ? s : (1 - weight) * own + weight * s; }
};

/// Where `p` goes under `map`, carried as `anchor` says.
Vec3 carry(const SweepMap& map, const Vec3& p, const Anchor& anchor);

/// Deforms every vertex of `mesh` by the forward map, or as its anchor says (carry). UVs, colours
/// and seams are kept; normals are recomputed from the deformed faces, summed across a seam where
/// the input's normals agree (a smooth surface cut by its UVs stays smooth) and not across a hard
/// edge (different input normals stay different).
/// @param anchors per vertex, or empty: every vertex swept
TriangleMesh deform_vertices(const TriangleMesh& mesh, const SweepMap& map,
                             const std::vector<Anchor>& anchors = {});
/// The same, in `mesh`'s own storage (what a modeller's deform modifier does to its copy): no new
/// positions, triangles or attributes, normals only where `mesh` had none.
TriangleMesh deform_vertices(TriangleMesh&& mesh, const SweepMap& map,
                             const std::vector<Anchor>& anchors = {});

/// What the mapping did to a mesh deformed by deform_vertices.
struct FoldCheck {
  std::size_t flipped = 0;  ///< triangles at a vertex where the map's Jacobian is not positive (it folds)
  std::size_t self_intersections_before = 0;  ///< intersecting triangle pairs of the input
  std::size_t self_intersections_after = 0;   ///< and of the result
};

/// The triangles of `mesh` at a vertex where the map's Jacobian determinant is not positive (forward
/// differences of carry()): the map itself folds there, a point past the bend's centre; or where it
/// tears (folding_vertices). A vertex
/// carried wholly rigidly never folds. A triangle's chord normal is not used: on a thin part of a
/// strong bend the chord triangles tilt while the surface does not fold.
std::size_t folding_triangles(const TriangleMesh& mesh, const SweepMap& map,
                              const std::vector<Anchor>& anchors = {});
/// Per vertex of `mesh`, whether the map folds there (folding_triangles' test), or tears: an edge
/// between swept vertices whose ends are more than 4 times farther apart along the skeleton than
/// in space (the nearest skeleton point jumps between them, and the triangle would be drawn out
/// into a sheet).
std::vector<char> folding_vertices(const TriangleMesh& mesh, const SweepMap& map,
                                   const std::vector<Anchor>& anchors = {});

/// Far places ride rigidly (docs/deformation.md, "Far places"): where the map folds on `mesh` (a
/// place farther from the skeleton than its bend allows), the place is carried rigidly with the
/// skeleton's frame at the median arc length of the surface around it, blended smoothly into the
/// sweep over half the places' distance from the skeleton (along the surface, across UV seams),
/// and the test repeated on the blend (four times at most). Vertices already wholly rigid keep
/// their anchors.
/// @param anchors per vertex (resized to the mesh), changed in place
/// @return the vertices carried so (0: the map folds nowhere)
std::size_t carry_folds_rigidly(const TriangleMesh& mesh, const SweepMap& map, std::vector<Anchor>& anchors);

/// The pairs of triangles of a mesh's welded surface that intersect other than along a shared edge
/// or vertex: CGAL's Polygon_mesh_processing::self_intersections, on the surface made of the mesh's
/// triangles (non-manifold places duplicated so it can be built). Counting stops at `limit`.
std::size_t self_intersections(const TriangleMesh& mesh, std::size_t limit = 10000);

/// A vertex slice_along() made: on edge a -> b of the mesh as it was then, at parameter t from a.
struct Slice {
  int a = 0, b = 0;
  double t = 0;
};

/// Cuts every triangle of `mesh` along the levels of `along` (each vertex's arc length along a
/// skeleton; a part carried rigidly gives all its vertices one, and is not cut) every `spacing`, so
/// a coarse mesh can bend: each triangle becomes the bands between
/// the levels it crosses, each band a fan. A crossing is interpolated along its edge (position,
/// UVs, normals, colours), made once per edge and level, so a seam's two copies of an edge are cut
/// alike and the seam stays closed. Only what must bend is cut: an edge across the skeleton is not.
/// A mesh with no edge longer along the skeleton than the spacing is left as it is. The spacing is
/// doubled until the result fits `max_triangles`.
/// @param along per vertex, extended with the new vertices' (their level)
/// @param made if given, receives each new vertex's edge and parameter, in the order they are added
/// @return whether the spacing asked for was kept
/// @throw std::invalid_argument when `along` is not one value per vertex
bool slice_along(TriangleMesh& mesh, std::vector<double>& along, double spacing,
                 std::size_t max_triangles = 2000000, std::vector<Slice>* made = nullptr);

/// How far apart two surfaces are.
struct SurfaceDistance {
  double hausdorff = 0;  ///< symmetric: the larger of the two one-sided maxima
  double mean = 0;       ///< over the vertices of both
};

/// Symmetric distances between surface `a` (its level set and its mesh) and mesh `b`, measured at
/// the vertices of each against the other's level set (trilinear, exact near the surface), in world units.
/// @param voxel_size of the level set built for `b`
SurfaceDistance compare_surfaces(const LevelSet& a, const TriangleMesh& a_mesh, const TriangleMesh& b,
                                 double voxel_size);

}  // namespace serpentine
