// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The job of `serpentine skeleton` as a library call: the structure's skeletons by the one
/// skeleton sequence (structure_skeleton), its report, and a figure of the lines over the
/// translucent surface (docs/skeletons.md).

#include <filesystem>
#include <string>
#include <vector>

#include "serpentine/core/assembly.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/skeleton/skeleton.h"

namespace serpentine {

/// A structure's skeletons, drawn.
struct SkeletonFigure {
  std::string input;           ///< the file the structure came from
  StructureSkeleton skeleton;  ///< both skeletons when the input was a volume
  std::vector<Vec3> samples;   ///< the smoothed curve, 201 points
  int levels = 3;
  double seconds = 0;  ///< the skeletons and the figure
  Assembly assembly;   ///< the surface (translucent), the curve and the graphs as thin tubes, a camera
};

/// Skeletonizes `mesh` (with `mask`, a volume's: both skeletons, compared) and draws them.
/// @param volume_input the structure came from a volume (seen from the patient's front, LPS), else a
///        mesh (seen as a modeller shows it, y up)
SkeletonFigure skeleton_figure(const TriangleMesh& mesh, const Volume* mask, double voxel, bool volume_input,
                               const std::string& input, const SkeletonOptions& options);

/// DIR/skeleton_mcf.obj, skeleton_thinning.obj, skeleton.obj, skeleton.glb, skeleton.png (at `spp`)
/// and report.json, queued.
OutputSet skeleton_files(const SkeletonFigure& figure, const std::filesystem::path& dir, int spp);

}  // namespace serpentine
