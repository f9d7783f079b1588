// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/curve/depth.h"

#include <cmath>
#include <string>

#include "serpentine/core/error.h"

namespace serpentine {

std::vector<double> depth_spacing(int count, DepthSpacing spacing, double change) {
  std::vector<double> d(std::size_t(count > 0 ? count : 0));
  if (spacing == DepthSpacing::uniform) {
    if (!(change > 0)) throw InputError("", "change", "a total depth change > 0 expected");
    for (int i = 0; i < count; ++i)
      d[std::size_t(i)] = count == 1 ? 0.0 : change * (count - 1 - i) / (count - 1);
    return d;
  }
  if (!(change > 1))
    throw InputError("", "change", "> 1 expected for logarithmic spacing (b = change^(1/n) must exceed 1)");
  const double b = std::pow(change, 1.0 / count);
  for (int i = 0; i < count; ++i) d[std::size_t(i)] = std::pow(b, count - i);
  return d;
}

Vec3 lift_to_depth(const Camera& camera, const ImageSize& image, const Vec2& px, double depth,
                   double offset) {
  // ray_direction has a unit component along forward, so this point lies on the plane exactly.
  return camera.position + (depth + offset) * camera.ray_direction(px, image);
}

}  // namespace serpentine
