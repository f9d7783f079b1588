// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Constrained sculpting by point radiation (thesis chapter 5, after Chen et al.): tool points
/// radiate Gaussian footprints into a separate sculpting volume; where it reaches the threshold the
/// original volume counts as removed, except voxels whose label the constraint protects. The
/// original volume is never modified. OpenVDB stays inside this stage.

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "serpentine/core/camera.h"
#include "serpentine/volume/volume.h"

namespace serpentine {

/// Which labels a stroke may remove.
struct SculptConstraint {
  std::vector<int> forbidden;  ///< never removed
  std::vector<int> only;       ///< when not empty, only these labels may be removed
  bool allows(int label) const;
};

/// The kernel. A single footprint removes every allowed voxel within `radius` of its point: the
/// Gaussian's sigma is chosen so that its value at `radius` is `threshold`. It writes out to where
/// it falls to `cutoff`, so overlapping footprints add up to a smooth, anti-aliased boundary.
struct RadiationParams {
  double radius = 2.0;     ///< world units (mm)
  double threshold = 0.5;  ///< sculpt value at which a voxel counts as removed
  double cutoff = 0.05;    ///< kernel values below this write nothing
  double sigma() const;    ///< the Gaussian's standard deviation
  double reach() const;    ///< distance at which the kernel falls to `cutoff`
};

/// The sculpting volume on a volume's voxel grid (an OpenVDB float grid: only touched voxels cost
/// memory).
class SculptGrid {
 public:
  /// @param labels the label volume the constraint is tested on (nearest voxel); may be null when
  ///        the constraint is empty
  SculptGrid(const VolumeGeometry& grid, const RadiationParams& params, const SculptConstraint& constraint,
             const Volume* labels);
  ~SculptGrid();
  SculptGrid(SculptGrid&&) noexcept;
  SculptGrid& operator=(SculptGrid&&) noexcept;

  /// Radiates one footprint at a world position.
  void radiate(const Vec3& world);
  void radiate(const std::vector<Vec3>& points);

  /// The accumulated sculpt value of a voxel (0 where nothing was written).
  double value(int i, int j, int k) const;
  bool removed(int i, int j, int k) const { return value(i, j, k) >= params_.threshold; }
  /// 0/1 (type u8) on the volume's grid: the voxels counted as removed.
  Volume removed_mask() const;
  std::size_t footprints() const { return footprints_; }
  /// Voxels the sculpting volume holds (touched by some footprint).
  std::size_t touched_voxels() const;
  const RadiationParams& params() const { return params_; }
  const VolumeGeometry& grid() const { return grid_; }
  /// The sculpting volume as the bytes of a .vdb file (grid "sculpt", the volume's transform).
  std::string encode_vdb() const;
  /// Adds a saved sculpting volume (a .vdb written by encode_vdb on the same grid) to this one, so a
  /// session's sculpt is reloaded and strokes continue from it.
  /// @throw InputError naming the file: unreadable, no float grid "sculpt", or another grid
  void load_vdb(const std::filesystem::path& path);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  VolumeGeometry grid_;
  RadiationParams params_;
  SculptConstraint constraint_;
  const Volume* labels_;
  std::size_t footprints_ = 0;
};

/// The sculpting tools of the thesis: each casts rays from image positions under the camera to the
/// first voxel of material, then spawns layers of points inward.
enum class Tool {
  drill,  ///< a circle or polygon of the image; layers along the view direction
  peel,   ///< a circle or polygon of the image; layers along the surface normal, inward
  laser,  ///< a 2D stroke (polyline) of the image, `radius_px` wide; layers along the view
};

/// One stroke of a tool.
struct ToolStroke {
  Tool tool = Tool::drill;
  Vec2 centre_px{0, 0};          ///< drill, peel: the mask's centre (image pixels, origin top left)
  std::vector<Vec2> path_px;     ///< laser: the stroke's polyline
  std::vector<Vec2> polygon_px;  ///< drill, peel: when not empty, the mask is this polygon (even-odd
                                 ///< rule), not the circle
  double radius_px = 10;         ///< the mask's radius (laser: half its width)
  double depth = 10;             ///< how far past the first surface points spawn (world units)
  double layer_spacing = 0;      ///< between point layers; 0: half the kernel radius
};

/// The tool points of a stroke: a ray per tool-mask sample (spaced so footprints overlap at the
/// volume's depth) finds the first voxel of material (`material` non-zero and not yet removed by
/// `sculpt`); points are spawned from there in layers down to `depth`.
std::vector<Vec3> tool_points(const Volume& material, const SculptGrid& sculpt, const Camera& camera,
                              const ImageSize& image, const ToolStroke& stroke);

}  // namespace serpentine
