// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/curve/metrics.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>

#include "serpentine/curve/arc_length.h"

namespace serpentine {
namespace {

/// Sign changes of the tangent's `axis` component, counting only where it dominates (|t_a| >= 0.5|t|).
int count_reversals(const std::vector<Vec2>& tangents, int axis) {
  int reversals = 0, sign = 0;
  for (const Vec2& t : tangents) {
    const double n = t.norm();
    if (n == 0 || std::abs(t[axis]) < 0.5 * n) continue;
    const int sg = t[axis] > 0 ? 1 : -1;
    if (sign != 0 && sg != sign) ++reversals;
    sign = sg;
  }
  return reversals;
}

void measure_sweep(const SnakingCurve& c, const std::vector<Vec2>& px, CurveMetrics& m) {
  const Grid& g = c.grid;
  m.cells_visited = double(c.path.nodes.size()) / g.size();
  std::vector<char> crossed(std::size_t(g.size()), 0);
  double x0 = std::numeric_limits<double>::infinity(), y0 = x0, x1 = -x0, y1 = -x0;
  for (const Vec2& p : px) {
    x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    if (!g.box.contains(p)) continue;
    const int col = std::min(g.cols - 1, int((p.x() - g.box.x0) / g.box.width() * g.cols));
    const int row = std::min(g.rows - 1, int((p.y() - g.box.y0) / g.box.height() * g.rows));
    crossed[std::size_t(g.id({row, col}))] = 1;
  }
  m.cells_crossed = double(std::count(crossed.begin(), crossed.end(), 1)) / g.size();
  const double w = std::max(0.0, std::min(x1, g.box.x1) - std::max(x0, g.box.x0));
  const double h = std::max(0.0, std::min(y1, g.box.y1) - std::max(y0, g.box.y0));
  m.box_covered = w * h / (g.box.width() * g.box.height());
}

}  // namespace

CurveMetrics measure_curve(const SnakingCurve& c, const Camera& camera, const ImageSize& image, int samples) {
  CurveMetrics m;
  const ArcLength arc(c.nurbs);
  m.length = arc.total();
  const std::vector<double> us = arc.uniform_params(samples);
  std::vector<Vec2> px, tan2;
  int toward = 0;
  m.min_radius_of_curvature = std::numeric_limits<double>::infinity();
  for (double u : us) {
    const auto d = c.nurbs.derivatives(u, 2);
    const Vec2 p = camera.project(d[0], image);
    px.push_back(p);
    tan2.push_back(camera.project(d[0] + 1e-3 * d[1].normalized() * m.length, image) - p);
    toward += d[1].dot(camera.position - d[0]) > 0;
    const double speed = d[1].norm(), k = d[1].cross(d[2]).norm() / (speed * speed * speed);
    if (k > 0) m.min_radius_of_curvature = std::min(m.min_radius_of_curvature, 1 / k);
  }
  m.toward_viewer = double(toward) / samples;
  // (1) snaking: switchbacks across the image axis with more of them.
  const int rx = count_reversals(tan2, 0), ry = count_reversals(tan2, 1);
  m.switchbacks = std::max(rx, ry);
  m.sweep_axis = rx >= ry ? "x" : "y";
  m.snakes = m.switchbacks >= 2;
  // (2) sweep.
  measure_sweep(c, px, m);
  // (3) caps: at each section end.
  for (const CurveSection& s : c.sections) {
    const auto d = c.nurbs.derivatives(arc.param_at(s.end * m.length), 1);
    const double cosang = d[1].normalized().dot((camera.position - d[0]).normalized());
    const double ang = rad_to_deg(std::acos(std::clamp(cosang, -1.0, 1.0)));
    const std::size_t k = m.cap_view_angle_deg.size();
    const double tilt = k < c.cap_tilt_deg.size() ? c.cap_tilt_deg[k] : 0.0;
    const double face = std::max(0.0, ang - tilt);  // the cap's normal turns toward the eye by the tilt
    const bool faces = ang <= c.cap_facing_deg + 1e-9 && face <= kCapFaceLimitDeg + 1e-9;
    m.cap_view_angle_deg.push_back(ang);
    m.cap_face_deg.push_back(face);
    m.cap_faces.push_back(faces);
    m.caps_facing_camera += faces;
  }
  // Geometry checks.
  m.node_depths_decreasing = true;
  for (std::size_t i = 1; i < c.node_points.size(); ++i)
    m.node_depths_decreasing &= camera.view_depth(c.node_points[i]) < camera.view_depth(c.node_points[i - 1]);
  for (std::size_t i = 0; i < c.control_node.size(); ++i) {
    if (c.control_node[i] < 0) continue;
    const Vec2 back = camera.project(c.nurbs.control_points[i], image);
    m.max_reprojection_error_px =
        std::max(m.max_reprojection_error_px, (back - c.pixels[std::size_t(c.control_node[i])]).norm());
  }
  return m;
}

}  // namespace serpentine
