// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The volume stage as the scene's `structure` and `context` blocks and `serpentine volume mesh`
/// use it: files in, a mask, a level set and a mesh out.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "serpentine/volume/level_set.h"
#include "serpentine/volume/volume.h"

namespace serpentine {

/// Which surface to extract from which files.
struct SurfaceSpec {
  std::filesystem::path volume;                      ///< the intensity volume, or the label volume alone
  std::optional<std::filesystem::path> label_file;   ///< labels on the same grid, when separate
  std::optional<std::filesystem::path> label_table;  ///< label names (volume_io.h lookup tables)
  std::vector<std::string> labels;                   ///< label ids or names from the table
  std::optional<std::pair<double, double>> range;    ///< or an intensity range
  std::optional<double> iso;                         ///< or an intensity iso-value
  std::optional<Box3> box;                           ///< the focal subvolume
  int level = 0;                                     ///< pyramid level: resolution halved `level` times
  LevelSetOptions level_set;
  double adaptivity = 0;            ///< volume-to-mesh adaptivity, 0 to 1
  const Volume* removed = nullptr;  ///< 0/1 on the same grid: voxels sculpted away (sculpt stage)
  int removed_smoothing = 0;        ///< extra level-set smoothing passes near the removed voxels
  bool keep_mask = false;           ///< keep the level-0 mask in Surface::mask (the skeleton stage thins it)
  /// false: only the mesh is wanted. A mask on its own grid (no voxel_size, adaptivity or sculpting)
  /// is then meshed straight from its voxels (mask_mesh.h), and Surface::level_set stays empty.
  bool level_set_wanted = true;
};

/// What the volume stage made of a SurfaceSpec.
struct Surface {
  VolumeGeometry grid;          ///< the source volume's grid (level 0)
  std::size_t mask_voxels = 0;  ///< voxels selected at level 0
  std::vector<int> label_ids;   ///< the labels selected (empty for intensity masks)
  LabelTable table;             ///< the spec's label table (empty when it names none)
  LevelSet level_set;           ///< empty when the spec did not want it and the mask was meshed directly
  TriangleMesh mesh;
  std::optional<Volume> mask;  ///< the 0/1 mask at level 0, when the spec asked to keep it
};

/// Reads the files, masks, builds the level set at `spec.level` and meshes it.
/// @param source the scene file or "command line", named in errors about the spec's fields
/// @param prefix what the spec's field names start with in errors: "structure." or "context." for
///        a scene block (also the level set's name), "--" for command-line options
Surface extract_surface(const SurfaceSpec& spec, const std::string& source, const std::string& prefix);

/// Label ids for `names` (each an integer id or a name in `table`). @throw InputError
std::vector<int> resolve_labels(const std::vector<std::string>& names, const LabelTable& table,
                                const std::string& source, const std::string& field);

}  // namespace serpentine
