// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Masks, narrow-band level sets and their meshes (thesis sections 4.1.1–4.1.2), and the resolution
/// pyramid (section 4.2). OpenVDB stays inside this stage: LevelSet hides its grid.

#include <array>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "serpentine/core/mesh.h"
#include "serpentine/volume/volume.h"

namespace serpentine {

/// An axis-aligned box, in world coordinates or in voxel indices (inclusive).
struct Box3 {
  Vec3 min{0, 0, 0}, max{0, 0, 0};
  bool voxels = false;  ///< true: min/max are voxel indices of the volume, not world positions
};

/// Which voxels form the structure: labels, an intensity range, or an iso-value, inside a box.
struct MaskSpec {
  std::vector<int> labels;                         ///< voxels whose label is one of these
  std::optional<std::pair<double, double>> range;  ///< or intensity in [lo, hi]
  std::optional<double> iso;                       ///< or intensity >= iso
  std::optional<Box3> box;                         ///< only voxels whose centre is in the box
};

/// The mask of `spec` as a 0/1 volume (type u8) on `source`'s grid. Labels are tested on `labels`,
/// intensities on `intensity`; either may be null when the spec does not need it.
/// @throw InputError (naming `source_name`) when the mask is empty
Volume make_mask(const Volume* intensity, const Volume* labels, const MaskSpec& spec,
                 const std::string& source_name);
/// The same, when one volume holds what `spec` tests and is not wanted afterwards: the mask is
/// made in its place (no second volume, no zero fill; docs/volumes.md, "Measured").
Volume make_mask(Volume&& tested, const MaskSpec& spec, const std::string& source_name);

/// The voxel-index bounds {min, max} (inclusive) of a mask's non-zero voxels; nullopt when empty.
std::optional<std::pair<std::array<int, 3>, std::array<int, 3>>> mask_bounds(const Volume& mask);

/// Options of level-set construction.
struct LevelSetOptions {
  double voxel_size = 0;  ///< world units; 0: the smallest spacing of the volume
  double half_width = 3;  ///< narrow band half-width, in voxels
  /// Passes of OpenVDB's level-set Gaussian filter against the staircase of binary masks (one pass
  /// turns the sphere sample's worst normal from 66° to 11° off the true one and moves the surface
  /// by 0.02 mm on average); 0 keeps the raw surface.
  int smoothing = 1;
};

/// A narrow-band signed-distance level set (OpenVDB FloatGrid, class GRID_LEVEL_SET): negative
/// inside, in world units, on an axis-aligned world grid of cubic voxels.
class LevelSet {
 public:
  LevelSet();
  ~LevelSet();
  LevelSet(LevelSet&&) noexcept;
  LevelSet& operator=(LevelSet&&) noexcept;

  double voxel_size() const;
  std::size_t active_voxels() const;
  /// The signed distance at a world position (trilinear), the background value far away.
  double distance(const Vec3& world) const;
  /// The grid's name in .vdb files.
  std::string name() const;
  void set_name(const std::string& name);

  struct Impl;
  explicit LevelSet(std::unique_ptr<Impl> impl);
  Impl& impl() const { return *impl_; }

 private:
  std::unique_ptr<Impl> impl_;
};

/// The level set of {x : value(x) >= iso}, `value` the trilinear interpolation of `volume`, in the
/// volume's world placement (spacing, origin, direction honoured; resampled onto cubic voxels).
/// Outside the grid counts as outside, so a structure touching the border is closed there.
/// @param region voxel-index bounds of `volume` to consider (default: all of it)
LevelSet level_set_from_volume(const Volume& volume, double iso, const LevelSetOptions& options = {},
                               std::optional<std::pair<std::array<int, 3>, std::array<int, 3>>> region = {});

/// The level set of a 0/1 mask: the 0.5 iso-surface of the interpolated mask, over its bounds.
LevelSet level_set_from_mask(const Volume& mask, const LevelSetOptions& options = {});

/// The level set of a closed, outward-oriented triangle mesh (OpenVDB mesh-to-volume), on cubic
/// voxels of `voxel_size` world units. @throw InputError (naming `source`) when it is empty
LevelSet level_set_from_mesh(const TriangleMesh& mesh, double voxel_size, const std::string& source,
                             double half_width = 3);

/// More passes of level-set Gaussian smoothing, only within `reach` voxels of `region`'s non-zero
/// voxels (a volume on any grid), fading out across a voxel there: how the context is smoothed where
/// sculpting cut it, so label boundaries uncovered by the cut do not alias (thesis Figure 5.6), and
/// the rest of the surface stays as it was.
void smooth_level_set_near(LevelSet& level_set, const Volume& region, int passes, int reach = 3);

/// The zero iso-surface of `level_set` by OpenVDB's volume-to-mesh, triangulated, with normals from
/// the level set's gradient. @param adaptivity 0 (uniform) to 1 (fewest triangles on flat parts)
TriangleMesh mesh_level_set(const LevelSet& level_set, double adaptivity = 0);

/// Encodes level sets as the bytes of one .vdb file (each with its name).
std::string encode_vdb(const std::vector<const LevelSet*>& grids);

/// Reads the first float level set (or fog volume) of a .vdb file as a LevelSet. @throw InputError
LevelSet read_vdb_level_set(const std::filesystem::path& path);

/// How halve() combines the 2×2×2 voxels of a block.
enum class Reduce { mean, majority };

/// One level down the resolution pyramid: half the voxels along each axis (odd dimensions round up;
/// the last block averages what it has), twice the spacing, voxel j covering voxels 2j and 2j+1.
/// Level k+1's voxel centre j lies at level k's continuous index 2j + 0.5.
Volume halve(const Volume& volume, Reduce reduce);

/// A continuous voxel index at pyramid level `from` expressed at level `to` (either direction).
Vec3 pyramid_index(const Vec3& ijk, int from, int to);

/// Levels 0 (the volume itself) to `levels` - 1.
std::vector<Volume> make_pyramid(const Volume& volume, int levels, Reduce reduce);

}  // namespace serpentine
