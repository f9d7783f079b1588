// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// What every stage that uses OpenVDB directly needs (volume, sculpt, deform): the library
/// initialized once, a volume's placement as an OpenVDB transform, and what a LevelSet holds.
/// Private: not installed, reached only by the stages that link serpentine_volume_openvdb
/// (docs/architecture.md). The ensure/transform helpers are defined in the volume stage.

#include <openvdb/openvdb.h>

#include <string>

#include "serpentine/volume/level_set.h"
#include "serpentine/volume/volume.h"

namespace serpentine {

/// openvdb::initialize(), once per process, from any thread.
void ensure_openvdb();

/// The grid transform whose index space is `g`'s voxel indices: direction cosines, anisotropic
/// spacing and origin included. OpenVDB maps row vectors: world = [i j k 1] · M.
openvdb::math::Transform::Ptr openvdb_transform(const VolumeGeometry& g);

/// `grids` as a .vdb file's bytes, the file's UUID a hash of its contents instead of OpenVDB's
/// random one: the same grids, the same bytes (docs/architecture.md, "Determinism").
std::string vdb_bytes(const openvdb::GridPtrVec& grids);

/// What a LevelSet holds.
struct LevelSet::Impl {
  openvdb::FloatGrid::Ptr grid;
};

/// The narrow-band level set of the zero crossing of `field` (any float grid, negative inside, on
/// any transform), on cubic voxels of `voxel_size`: the band around the field's crossing voxels
/// sampled from the field and swept into distance (the band's own sweep), the tiles
/// flood-filled (docs/volumes.md, "Level sets"). Unlike OpenVDB's levelSetRebuild, enclosed
/// cavities stay hollow.
LevelSet level_set_from_field(const openvdb::FloatGrid& field, double voxel_size, double half_width);
/// The same for a field already on the level set's cubic voxels whose active voxels reach at least
/// `half_width` + 1 voxels beyond its zero crossing everywhere (its background `half_width` voxels):
/// those voxels are the band, swept into distance in place (no crossings dilated into a band, no
/// second grid). The same band voxels as level_set_from_field where the field covers its band.
LevelSet level_set_in_place(openvdb::FloatGrid::Ptr field, double half_width);

}  // namespace serpentine
