// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// What every stage that uses OpenVDB directly needs (volume, sculpt, deform): the library
/// initialized once, and a volume's placement as an OpenVDB transform. Include it only from a
/// stage's sources that link OpenVDB, never from another public header.

#include <openvdb/openvdb.h>

#include <mutex>

#include "serpentine/volume/level_set.h"
#include "serpentine/volume/volume.h"

namespace serpentine {

/// openvdb::initialize(), once per process, from any thread.
inline void ensure_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

/// The grid transform whose index space is `g`'s voxel indices: direction cosines, anisotropic
/// spacing and origin included. OpenVDB maps row vectors: world = [i j k 1] · M.
inline openvdb::math::Transform::Ptr openvdb_transform(const VolumeGeometry& g) {
  const Eigen::Matrix3d a = g.index_to_world_matrix();
  const openvdb::math::Mat4d m(a(0, 0), a(1, 0), a(2, 0), 0.0,  //
                               a(0, 1), a(1, 1), a(2, 1), 0.0,  //
                               a(0, 2), a(1, 2), a(2, 2), 0.0,  //
                               g.origin.x(), g.origin.y(), g.origin.z(), 1.0);
  return openvdb::math::Transform::createLinearTransform(m);
}

/// What a LevelSet holds.
struct LevelSet::Impl {
  openvdb::FloatGrid::Ptr grid;
};

/// The narrow-band level set of the zero crossing of `field` (any float grid, negative inside, on
/// any transform), on cubic voxels of `voxel_size`: the crossing meshed, its unsigned distance
/// rasterized, each band voxel signed by the field, the tiles flood-filled. Unlike OpenVDB's
/// levelSetRebuild, enclosed cavities stay hollow.
LevelSet level_set_from_field(const openvdb::FloatGrid& field, double voxel_size, double half_width);

}  // namespace serpentine
