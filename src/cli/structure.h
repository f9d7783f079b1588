// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The scene's structure laid along its sections of the snaking curve: its surface and skeleton
// before the curve is built (the curve starts where the skeleton does), then both deformations,
// the sections as parts, and the report's `deformation` object.
#include <nlohmann/json.hpp>
#include <vector>

#include "serpentine/core/assembly.h"
#include "serpentine/deform/deform.h"
#include "serpentine/model/scene.h"
#include "serpentine/skeleton/skeleton.h"
#include "serpentine/volume/surface.h"

namespace serpentine::cli {

/// The structure in its original place.
struct StructureSource {
  bool is_mesh = false;
  TriangleMesh mesh;        ///< level 0 (a volume's), or the user's mesh with its UVs
  LevelSet level_set;       ///< level 0, or the mesh's
  double voxel = 1;         ///< the level-0 voxel, the unit of the agreement
  NurbsCurve skeleton;      ///< the smoothed skeleton, oriented start → end as it is laid
  StructureSkeleton found;  ///< what the skeleton stage found (empty for a straight axis)
  std::vector<int> label_ids;
  LabelTable table;
  double seconds = 0;
};

/// Meshes the structure and finds its skeleton. Of the skeleton's two ends the one whose tangent
/// heads more toward `next_node` (the curve's second node) starts, unless the scene's
/// deform.reverse says otherwise.
StructureSource prepare_structure(const Scene& scene, const Vec3& next_node);

/// The curve parameters that start the curve at the skeleton's start, along its tangent.
CurveParams attached_curve(const Scene& scene, const StructureSource& source);

/// The structure deformed.
struct DeformedStructure {
  std::vector<Part> parts;      ///< one per structure section (a mesh structure: one in all)
  std::vector<LevelSet> grids;  ///< the sections' deformed level sets
  TriangleMesh grid_mesh;       ///< the whole structure by the grid deformation
  TriangleMesh vertex_mesh;     ///< and by the vertex deformation
  nlohmann::json report;        ///< the report's `deformation` object
};

DeformedStructure deform_structure(const Scene& scene, const SnakingCurve& curve,
                                   const StructureSource& source);

/// The sections whose source is "image": the scene's cross-section image swept along the curve,
/// one part per layer left (a section strips its index among the image sections, or its `strip`).
struct SweptSections {
  std::vector<Part> parts;
  std::vector<LevelSet> grids;
  nlohmann::json report;  ///< the report's `cross_section` object
};

SweptSections sweep_image_sections(const Scene& scene, const SnakingCurve& curve);

}  // namespace serpentine::cli
