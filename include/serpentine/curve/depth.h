// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Depth assignment by reverse projection onto view-aligned planes (thesis section 3.3).

#include <vector>

#include "serpentine/core/camera.h"

namespace serpentine {

/// How depths are spaced over the path's nodes.
enum class DepthSpacing {
  uniform,  ///< d_i falls linearly from D_change (i = 0, farthest) to 0 (last node)
  log,      ///< eq. 3.1: b = D_change^(1/c_num), d_i = b^(c_num - i), c_num = number of nodes
};

/// The depths d_i (world units) of `count` nodes, i = 0 farthest. Strictly decreasing.
/// @param change D_change, the total depth change, world units: > 0 (uniform), > 1 (log)
/// @throw InputError (field `change`) when the spacing cannot be strictly decreasing
std::vector<double> depth_spacing(int count, DepthSpacing spacing, double change);

/// Eq. 3.2: the point where the camera ray through pixel `px` meets the view-aligned plane through
/// `camera.position + (depth + offset) * forward` (normal = -forward). World units.
Vec3 lift_to_depth(const Camera& camera, const ImageSize& image, const Vec2& px, double depth, double offset);

}  // namespace serpentine
