// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// A scalar volume on a regular grid placed in the world: dimensions, voxel spacing, origin and
/// direction cosines, as ITK, NRRD and NIfTI define them. Every stage works in world coordinates
/// (millimetres; for medical formats ITK's physical space, LPS).
///
/// index_to_world(i) = origin + direction · diag(spacing) · i, with i the continuous voxel index
/// (voxel centres at integers).

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "serpentine/core/geometry.h"

namespace serpentine {

/// The scalar type a file stores; values are held as float whatever the file's type.
enum class ScalarType { u8, i8, u16, i16, u32, i32, f32, f64 };

/// "uint8", "int16", "float32", ... as `volume info` prints it.
const char* scalar_type_name(ScalarType type);

/// Where a grid sits in the world.
struct VolumeGeometry {
  std::array<int, 3> dims{0, 0, 0};                         ///< voxels along i, j, k
  Vec3 spacing{1, 1, 1};                                    ///< world units per voxel along i, j, k (> 0)
  Vec3 origin{0, 0, 0};                                     ///< world position of voxel (0, 0, 0)'s centre
  Eigen::Matrix3d direction = Eigen::Matrix3d::Identity();  ///< columns: the i, j, k axes (unit)

  std::size_t voxel_count() const {
    return static_cast<std::size_t>(dims[0]) * static_cast<std::size_t>(dims[1]) *
           static_cast<std::size_t>(dims[2]);
  }
  /// The 3×3 matrix taking a continuous index to a world offset: direction · diag(spacing).
  Eigen::Matrix3d index_to_world_matrix() const { return direction * spacing.asDiagonal(); }
  Vec3 index_to_world(const Vec3& ijk) const { return origin + index_to_world_matrix() * ijk; }
  Vec3 world_to_index(const Vec3& world) const;
  /// Same dims, and spacing, origin and direction equal within `tolerance` (world units).
  bool same_grid(const VolumeGeometry& other, double tolerance = 1e-4) const;
  /// World-space axis-aligned bounds of the voxel centres: {min, max}.
  std::pair<Vec3, Vec3> world_bounds() const;
};

/// A scalar volume. values[i + dims[0] * (j + dims[1] * k)].
struct Volume {
  VolumeGeometry geometry;
  ScalarType type = ScalarType::f32;  ///< the type stored in the file it came from
  std::vector<float> values;

  std::size_t index(int i, int j, int k) const {
    return static_cast<std::size_t>(i) +
           static_cast<std::size_t>(geometry.dims[0]) *
               (static_cast<std::size_t>(j) + static_cast<std::size_t>(geometry.dims[1]) * k);
  }
  float at(int i, int j, int k) const { return values[index(i, j, k)]; }
  /// {min, max} of the values; {0, 0} for an empty volume.
  std::pair<double, double> range() const;
  /// The value at a continuous index by trilinear interpolation; `outside` beyond the grid.
  double sample(const Vec3& ijk, double outside) const;
};

/// A named label of a segmentation.
struct LabelInfo {
  std::string name;
  std::array<double, 3> color{0.8, 0.8, 0.8};  ///< sRGB in [0, 1]
};

/// Label id → name and colour, from a lookup-table file.
using LabelTable = std::map<int, LabelInfo>;

/// Voxel count per label id, for an integer-valued volume.
std::map<int, std::size_t> label_histogram(const Volume& labels);

/// Whether every value is an integer: label volumes are; intensity volumes usually are not.
bool integer_valued(const Volume& volume);

/// Whether `path`'s file name ends with `suffix` (".nii.gz"), ignoring case: how every reader and
/// writer picks a format.
bool has_suffix(const std::filesystem::path& path, const char* suffix);

}  // namespace serpentine
