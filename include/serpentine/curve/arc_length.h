// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Arc-length parametrisation of a NURBS curve.

#include <vector>

#include "serpentine/curve/nurbs.h"

namespace serpentine {

/// A table of arc length against parameter, built by Gauss–Legendre quadrature of |C'(u)| on
/// `per_span` sub-intervals of every knot span; lookups refine inside a sub-interval.
class ArcLength {
 public:
  /// @param curve must outlive this object
  explicit ArcLength(const NurbsCurve& curve, int per_span = 32);

  /// Total length, world units.
  double total() const { return s_.back(); }
  /// Arc length from u_min to `u`, world units.
  double length_at(double u) const;
  /// The parameter where the arc length from u_min is `s` (clamped to [0, total()]); Newton
  /// iteration to 1e-12 of the total length.
  double param_at(double s) const;
  /// `count` parameters at equal arc-length steps, from u_min to u_max inclusive (count >= 2).
  std::vector<double> uniform_params(int count) const;

 private:
  double integrate(double a, double b) const;
  const NurbsCurve& curve_;
  std::vector<double> u_, s_;
};

}  // namespace serpentine
