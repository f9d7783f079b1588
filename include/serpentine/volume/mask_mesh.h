// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// A mask's surface straight from its voxels, without a level set (docs/volumes.md, "Meshing a
/// mask"): marching cubes on the mask's inside/outside signs, each vertex placed along its edge where
/// a binomial smoothing of the mask crosses one half.

#include <cstdint>

#include "serpentine/core/mesh.h"
#include "serpentine/volume/volume.h"

namespace serpentine {

/// The most smoothing passes mesh_mask takes (its taps along a row fit one 64-bit word).
constexpr int kMaskMeshMaxSmoothing = 8;

/// How mesh_mask smooths and what it adds.
struct MaskMeshOptions {
  /// Passes of the binomial filter (1 4 6 4 1)/16 along each axis that place the vertices along
  /// their edges; 0 puts every vertex at its edge's midpoint (the mask's own staircase). 0 to
  /// kMaskMeshMaxSmoothing (else InputError).
  int smoothing = 1;
  bool normals = true;  ///< area-weighted vertex normals
};

/// The closed, outward-oriented surface between the voxels of `values` at or above `iso` and the
/// rest, in `geometry`'s world placement. Outside the grid counts as outside, so a mask touching the
/// border is closed there. Inside voxels are joined across faces only (6-connected), so the surface
/// is a 2-manifold: every edge has two triangles, every vertex a disk of them. Empty when no voxel
/// is inside.
TriangleMesh mesh_mask(const Volume& values, double iso, const MaskMeshOptions& options = {});

/// The same on bytes, `geometry.dims` of them, x fastest (NumPy's C order of a (k, j, i) array).
TriangleMesh mesh_mask(const std::uint8_t* values, const VolumeGeometry& geometry, double iso,
                       const MaskMeshOptions& options = {});

}  // namespace serpentine
