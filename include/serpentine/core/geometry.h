// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Small geometric value types shared by every stage (Eigen only).

#include <Eigen/Core>
#include <vector>

namespace serpentine {

using Vec2 = Eigen::Vector2d;  ///< a 2D point or vector; image positions are pixels, origin top left
using Vec3 = Eigen::Vector3d;  ///< a 3D point or vector in world units (millimetres for scans)

/// An axis-aligned rectangle on the image, in pixels: x0 < x1, y0 < y1 (y grows downward).
struct Box2 {
  double x0 = 0, y0 = 0, x1 = 1, y1 = 1;
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
  bool contains(const Vec2& p) const { return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1; }
};

/// A polyline: #P points in order.
using Polyline3 = std::vector<Vec3>;
using Polyline2 = std::vector<Vec2>;

constexpr double kPi = 3.14159265358979323846;
inline double deg_to_rad(double deg) { return deg * kPi / 180.0; }
inline double rad_to_deg(double rad) { return rad * 180.0 / kPi; }

}  // namespace serpentine
