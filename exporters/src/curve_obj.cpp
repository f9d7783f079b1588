// SPDX-License-Identifier: GPL-3.0-or-later
#include <fmt/format.h>

#include "serpentine/curve/arc_length.h"
#include "serpentine/exporters/curve_files.h"

namespace serpentine {

std::string curve_obj(const SnakingCurve& c, int samples) {
  std::string out = "# Serpentine snaking curve, world units\n";
  const ArcLength arc(c.nurbs);
  out += fmt::format("# length {:.6f}, degree {}, {} control points\n", arc.total(), c.nurbs.degree,
                     c.nurbs.control_points.size());
  out += "o snaking_curve\n";
  for (double u : arc.uniform_params(samples)) {
    const Vec3 p = c.nurbs.point(u);
    out += fmt::format("v {:.9g} {:.9g} {:.9g}\n", p.x(), p.y(), p.z());
  }
  out += "l";
  for (int i = 1; i <= samples; ++i) out += fmt::format(" {}", i);
  out += "\no control_polygon\n";
  for (const Vec3& p : c.nurbs.control_points)
    out += fmt::format("v {:.9g} {:.9g} {:.9g}\n", p.x(), p.y(), p.z());
  out += "l";
  for (std::size_t i = 1; i <= c.nurbs.control_points.size(); ++i)
    out += fmt::format(" {}", std::size_t(samples) + i);
  return out + "\n";
}

}  // namespace serpentine
