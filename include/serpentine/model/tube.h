// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Generalized cylinders along the snaking curve (thesis sections 4.2, 6.3, 6.4.1): per-section
/// concentric layers, focal caps flared and tilted toward the viewer, and the clearance check that
/// keeps a tube from folding over itself or touching another row of the snake.

#include <string>
#include <vector>

#include "serpentine/core/assembly.h"
#include "serpentine/curve/clearance.h"
#include "serpentine/curve/nurbs.h"

namespace serpentine {

/// One section of tube: the arc-length interval it covers and its concentric layers.
struct TubeSection {
  double s0 = 0, s1 = 1;            ///< arc-length bounds, world units (s0 < s1)
  std::vector<std::string> names;   ///< #L layer names, outermost first
  std::vector<double> radii;        ///< #L radii, world units, strictly decreasing, > 0
  std::vector<Material> materials;  ///< #L
  double cap_scale = 1.6;           ///< radius of the cap over the tube's radius, >= 1
  double cap_tilt_deg = 25;         ///< tilt of the cap plane toward the eye, degrees in [0, 90]
  int index = -1;                   ///< the scene's section index in part names (-1: the list's)
};

/// Tessellation of the tubes.
struct TubeOptions {
  int segments = 48;            ///< vertices around each ring
  double max_turn_deg = 3;      ///< largest tangent turn between consecutive rings
  double max_step_radii = 0.5;  ///< largest ring spacing, in outer radii
};

/// One closed, manifold, outward-oriented mesh per (section, layer), named
/// `section_<k>/<layer>`. A layer with a layer inside it is a thick-walled pipe whose inner wall is
/// the next layer's radius; the innermost is solid. Its ends are planar faces: the end face lies in
/// the tilted cap plane, so the caps of a section show its layers as rings; each later section
/// starts just behind the previous cap, parallel to it, and emerges from it.
/// u runs around (0..1), v along arc length in units of the layer's circumference.
/// @param eye the camera position caps tilt towards
/// @throw std::invalid_argument for inconsistent sections (a broken precondition)
std::vector<Part> build_tube(const NurbsCurve& curve, const Vec3& eye,
                             const std::vector<TubeSection>& sections, const TubeOptions& options = {});

/// Where the tubes come too close: to the curve's own bends (radius of curvature) or to another,
/// non-neighbouring part of the curve.
struct ClearanceReport : Clearance {
  /// The factor (<= 1) that all radii must be scaled by to clear both conditions with 5% to spare;
  /// 1 when they already clear.
  double shrink_factor = 1;
  bool clear() const { return min_curvature_ratio >= 1 && min_gap_ratio >= 1; }
  /// One line for logs and errors, naming the worst places.
  std::string describe() const;
};

/// Checks the outer radius (with the caps' flare) against the curve. O(n^2) in the number of samples.
ClearanceReport check_clearance(const NurbsCurve& curve, const std::vector<TubeSection>& sections,
                                int samples = 1500);

/// The same sections with every radius multiplied by `factor`.
std::vector<TubeSection> scaled(std::vector<TubeSection> sections, double factor);

}  // namespace serpentine
