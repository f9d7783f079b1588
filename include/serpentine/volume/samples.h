// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Synthetic segmented volumes: the samples `serpentine sample` writes and the tests use, each with
/// a known shape to test against.

#include <optional>
#include <string>
#include <vector>

#include "serpentine/volume/volume.h"

namespace serpentine {

/// A synthetic segmented volume: labels always, intensities when the sample has them.
struct SampleVolume {
  std::string name;
  std::optional<Volume> intensity;
  Volume labels;
  LabelTable table;
};

/// The names `make_sample` knows, in the order `serpentine sample --help` lists them.
const std::vector<std::string>& sample_names();

/// Builds a sample. @param size voxels along the longest side (default per sample when 0)
/// @throw InputError for an unknown name or a size out of range
///
/// - coax: a straight coaxial cable along z, four nested labels (1 core, 2 insulation, 3 shield,
///   4 jacket; radii 0.2, 0.5, 0.65, 0.9 of the cable's radius), spacing 0.5 mm.
/// - vessel: a bent vessel (label 2, radius 3 mm) along a 3D curve through a block of tissue
///   (label 1) with noisy intensities (tissue 100 ± 15, vessel 300 ± 15, air 0), spacing 0.6 mm.
/// - lshape: the L-shaped pair of hexahedra of thesis Figure 4.9 (label 1), spacing 1 mm.
/// - sphere: a ball of radius 20 mm (label 1) on anisotropic voxels (0.8, 1.0, 1.6 mm) with direction
///   cosines rotated 30° about z and 20° about x, the analytic test of world placement.
/// - layered-cube: the layered cube of thesis Figure 5.4, spacing 1 mm: an outer layer (label 1,
///   "skin") 15% of the side thick, an inner one (label 2) and a ball at the centre (label 3, radius
///   20% of the side), the layer a sculpt must stop at.
SampleVolume make_sample(const std::string& name, int size = 0);

/// The centreline of the vessel sample in world coordinates, `n` points (tests compare against it).
std::vector<Vec3> vessel_centreline(const SampleVolume& vessel, int n);

/// The sphere sample's centre and radius in world coordinates.
struct SphereTruth {
  Vec3 centre;
  double radius;
};
SphereTruth sphere_truth(const SampleVolume& sphere);

}  // namespace serpentine
