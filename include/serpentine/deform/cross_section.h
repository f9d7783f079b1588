// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Image-swept volumes (thesis section 6.4.1): a 2D cross-section, a label or colour image whose
/// colours are quantized to layers, swept along the snaking curve (the coaxial cable of Figure
/// 6.13, a plant stem, a fossil).

#include <string>
#include <vector>

#include "serpentine/core/image.h"
#include "serpentine/core/mesh.h"
#include "serpentine/deform/deform.h"

namespace serpentine {

/// One layer of a cross-section: the pixels of one colour.
struct CrossSectionLayer {
  Color color;      ///< linear
  std::string hex;  ///< "#rrggbb", as the image has it
  std::size_t pixels = 0;
  double outer_radius = 0;      ///< the farthest pixel from the image centre, world units
  double mean_radius = 0;       ///< the mean distance of its pixels from the image centre, world units
  std::vector<float> distance;  ///< #width*height signed distance to the layer's pixels, pixels (< 0 inside)
};

/// A cross-section image: the curve passes through its centre, x to the right and y up in the
/// curve's normal and binormal directions.
struct CrossSection {
  int width = 0, height = 0;
  double pixel_size = 1;                  ///< world units per pixel
  std::vector<CrossSectionLayer> layers;  ///< outermost first (by mean radius)

  /// The signed distance to layer `k` at image-plane position (x, y), world units (bilinear; far
  /// outside the image it grows with the distance to it).
  double distance(std::size_t k, double x, double y) const;
};

/// A cross-section image's layers. Transparent pixels, and pixels of the colour at the image's corners,
/// are empty; the other colours are the layers (quantized to 5 bits per channel; a colour near a
/// more frequent one, or a mix of two, as antialiased edges are, joins the nearest).
/// @param source names the image in errors (its file)
/// @throw InputError naming `source` when the image has no layer
CrossSection cross_section_from_image(const RgbaImage& image, double pixel_size, const std::string& source);

/// Layer `k` swept along `target` on cubic voxels of `voxel_size`, its image scaled by
/// `profile(s)` (null: 1) and rolled by `roll_rad(s)` (null: 0) at arc length s; options say
/// where (reach: at least the layer's outer radius times the largest scale).
LevelSet sweep_cross_section(const CrossSection& section, std::size_t k, const SweepCurve& target,
                             const std::function<double(double)>& profile,
                             const std::function<double(double)>& roll_rad, double voxel_size,
                             const GridDeformOptions& options, GridDeformStats* stats = nullptr);

}  // namespace serpentine
