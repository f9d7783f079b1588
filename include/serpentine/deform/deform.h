// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The sweep deformation (thesis section 4.1.5) two ways: on a VDB level set by inverse mapping,
/// and on mesh vertices by the forward map; and how far apart two deformed surfaces are.

#include <functional>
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

/// Deforms every vertex of `mesh` by the forward map (OpenMesh), normals recomputed from the
/// deformed faces, UVs kept.
TriangleMesh deform_vertices(const TriangleMesh& mesh, const SweepMap& map);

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
