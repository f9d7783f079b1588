// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The thesis's three quality criteria (section 6.1), measured: does the curve snake, does it sweep
/// the bounding area, is it oriented towards the viewer (and do the focal caps face the camera).

#include <string>
#include <vector>

#include "serpentine/curve/snaking_curve.h"

namespace serpentine {

/// Measured quality of a snaking curve. Fractions are in [0, 1].
struct CurveMetrics {
  // (1) snaking
  int switchbacks = 0;     ///< reversals of the projected curve along its sweep axis
  std::string sweep_axis;  ///< "x" or "y": the image axis the switchbacks run across
  bool snakes = false;     ///< at least two switchbacks (an S)
  // (2) sweep of the bounding area
  double cells_visited = 0;  ///< path nodes / all grid cells (excluded cells count against it)
  double cells_crossed = 0;  ///< grid cells of B that the projected curve passes through
  double box_covered = 0;    ///< area of the projected curve's bounding box inside B / area of B
  // (3) orientation towards the viewer
  double toward_viewer = 0;                ///< fraction of arc length whose tangent points towards the camera
  std::vector<double> cap_view_angle_deg;  ///< per section end: angle between tangent and the
                                           ///< direction to the eye, degrees
  std::vector<double> cap_face_deg;        ///< per section end: the same for the cap's tilted face
  std::vector<bool> cap_faces;             ///< per section end: both within their limits
  int caps_facing_camera = 0;  ///< caps within the limits (curve.cap_facing_deg, kCapFaceLimitDeg)
  // geometry
  double length = 0;                     ///< arc length, world units
  double min_radius_of_curvature = 0;    ///< world units, over the sampled curve
  bool node_depths_decreasing = false;   ///< view depths of the lifted nodes strictly decrease
  double max_reprojection_error_px = 0;  ///< control points of nodes against their pixels
};

/// Measures `curve` from `samples` points equally spaced in arc length.
CurveMetrics measure_curve(const SnakingCurve& curve, const Camera& camera, const ImageSize& image,
                           int samples = 2000);

}  // namespace serpentine
