// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Non-uniform rational B-spline curves (thesis section 3.4), after Piegl & Tiller, "The NURBS
/// Book": span search (A2.1), basis derivatives (A2.3), rational derivatives (A4.2), knot
/// insertion (A5.1).

#include <array>
#include <vector>

#include "serpentine/core/geometry.h"

namespace serpentine {

/// A NURBS curve of degree p with n+1 control points, weights > 0 and a knot vector of n+p+2
/// non-decreasing values. The curve is defined on [knots[p], knots[n+1]].
struct NurbsCurve {
  static constexpr int kMaxDegree = 7;  ///< scenes ask for at most 5
  static constexpr int kMaxOrder = 3;   ///< of derivatives()
  /// C(u), C'(u), C''(u), C'''(u); those above the order asked for are zero.
  using Derivatives = std::array<Vec3, kMaxOrder + 1>;

  int degree = 3;
  std::vector<Vec3> control_points;  ///< #n+1, world units
  std::vector<double> weights;       ///< #n+1, > 0
  std::vector<double> knots;         ///< #n+p+2

  double u_min() const { return knots[std::size_t(degree)]; }
  double u_max() const { return knots[knots.size() - std::size_t(degree) - 1]; }

  /// The knot span index i with knots[i] <= u < knots[i+1] (the last span for u = u_max).
  int find_span(double u) const;
  /// C(u).
  Vec3 point(double u) const;
  /// C(u), C'(u), ..., C^(order)(u) (derivatives with respect to u), order at most kMaxOrder.
  /// Allocates nothing. @throw std::invalid_argument for a higher order or a degree above kMaxDegree.
  Derivatives derivatives(double u, int order) const;
  /// Every basis function value R_i(u) = N_i,p(u) (non-rational), #n+1 values summing to 1.
  std::vector<double> basis(double u) const;
  /// Checks sizes, weights and knot order. @throw std::invalid_argument when inconsistent (a broken
  /// precondition: every curve Serpentine builds is consistent).
  void validate() const;
};

/// A clamped knot vector on [0, 1] with uniform interior knots for `count` control points.
std::vector<double> clamped_uniform_knots(int count, int degree);

/// The clamped uniform B-spline of `control` (unit weights), its degree lowered to fit when there
/// are too few points (at least two).
NurbsCurve clamped_bspline(const std::vector<Vec3>& control, int degree = 3);

/// The same curve with knot `u` inserted once (Boehm's algorithm in homogeneous coordinates).
NurbsCurve insert_knot(const NurbsCurve& curve, double u);

}  // namespace serpentine
