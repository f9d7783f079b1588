// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Rotation-minimizing frames along a curve (thesis section 4.1.4) by the double reflection method
/// of Wang, Jüttler, Zheng and Liu, "Computation of Rotation Minimizing Frames", ACM TOG 2008.

#include <vector>

#include "serpentine/core/geometry.h"

namespace serpentine {

struct NurbsCurve;
class ArcLength;

/// A frame on a curve: unit tangent, normal and binormal (right-handed: binormal = tangent × normal).
struct Frame {
  Vec3 origin;
  Vec3 tangent, normal, binormal;
  double s = 0;  ///< arc length from the curve's start, world units
  double u = 0;  ///< curve parameter
};

/// Double-reflection frames at sample points `x` (#N) with unit tangents `t` (#N), starting from
/// normal `r0` (projected orthogonal to t[0] and normalized). Fourth-order accurate in the step.
std::vector<Frame> rotation_minimizing_frames(const std::vector<Vec3>& x, const std::vector<Vec3>& t,
                                              const Vec3& r0);

/// A unit vector orthogonal to `t`, as close to `hint` as possible (any orthogonal vector when
/// `hint` is parallel to `t`).
Vec3 orthogonal_to(const Vec3& t, const Vec3& hint);

/// Rotation-minimizing frames at `count` points equally spaced in arc length along `curve`; the
/// first normal is `hint` made orthogonal to the start tangent.
std::vector<Frame> curve_frames(const NurbsCurve& curve, const ArcLength& arc, int count, const Vec3& hint);

}  // namespace serpentine
