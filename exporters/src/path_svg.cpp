// SPDX-License-Identifier: GPL-3.0-or-later
// path.svg: what an illustrator checks before anything is modelled: where the path runs on the
// image, how the curve projects, where the focal caps sit and which way they face.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>

#include "serpentine/core/mesh.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/frames.h"
#include "serpentine/exporters/curve_files.h"

namespace serpentine {
namespace {

std::string points_attr(const std::vector<Vec2>& pts) {
  std::string s;
  for (const Vec2& p : pts) s += fmt::format("{:.2f},{:.2f} ", p.x(), p.y());
  if (!s.empty()) s.pop_back();
  return s;
}

void draw_grid(std::string& svg, const Grid& g) {
  const Box2& b = g.box;
  svg += "<g id=\"grid\" stroke=\"#d9d6cf\" stroke-width=\"1\">\n";
  for (int c = 1; c < g.cols; ++c) {
    const double x = b.x0 + b.width() * c / g.cols;
    svg +=
        fmt::format("  <line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\"/>\n", x, b.y0, x, b.y1);
  }
  for (int r = 1; r < g.rows; ++r) {
    const double y = b.y0 + b.height() * r / g.rows;
    svg +=
        fmt::format("  <line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\"/>\n", b.x0, y, b.x1, y);
  }
  svg += "</g>\n";
  svg += fmt::format(
      "<rect id=\"box\" x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"none\" "
      "stroke=\"#c2185b\" stroke-width=\"2\" stroke-dasharray=\"10 6\"/>\n",
      b.x0, b.y0, b.width(), b.height());
}

void draw_nodes(std::string& svg, const SnakingCurve& c) {
  const Grid& g = c.grid;
  svg += fmt::format(
      "<polyline id=\"path\" points=\"{}\" fill=\"none\" stroke=\"#7a869a\" stroke-width=\"1.5\" "
      "stroke-dasharray=\"6 4\"/>\n",
      points_attr(c.pixels));
  svg += "<g id=\"nodes\" font-family=\"sans-serif\" font-size=\"12\" fill=\"#37474f\">\n";
  for (int id = 0; id < g.size(); ++id) {
    const Vec2 p = g.position[std::size_t(id)];
    if (!g.excluded[std::size_t(id)]) continue;
    svg += fmt::format(
        "  <path d=\"M{:.2f},{:.2f} l12,12 m0,-12 l-12,12\" stroke=\"#d32f2f\" stroke-width=\"2.5\"/>\n",
        p.x() - 6, p.y() - 6);
  }
  for (std::size_t i = 0; i < c.path.nodes.size(); ++i) {
    const Vec2 grid_p = g.position[std::size_t(g.id(c.path.nodes[i]))];
    const Vec2 p = c.pixels[i];
    if ((grid_p - p).norm() > 1e-9) {  // a moved node: where it was, an arrow, where it is
      svg += fmt::format(
          "  <circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"5\" fill=\"none\" stroke=\"#2e7d32\" "
          "stroke-width=\"2\"/>\n",
          grid_p.x(), grid_p.y());
      svg += fmt::format(
          "  <line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#d32f2f\" "
          "stroke-width=\"1.5\" marker-end=\"url(#arrow)\"/>\n",
          grid_p.x(), grid_p.y(), p.x(), p.y());
    }
    svg += fmt::format("  <circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"4\"/>\n", p.x(), p.y());
    svg += fmt::format("  <text x=\"{:.2f}\" y=\"{:.2f}\">{}</text>\n", p.x() + 7, p.y() - 7, i);
  }
  for (const auto& [cell, name] : {std::pair{c.start, "s"}, std::pair{c.end, "t"}}) {
    const Vec2 p = c.pixels[cell == c.start ? 0 : c.pixels.size() - 1];
    svg += fmt::format(
        "  <circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"10\" fill=\"none\" stroke=\"#37474f\" "
        "stroke-width=\"2\"/>\n",
        p.x(), p.y());
    svg += fmt::format("  <text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"16\" font-weight=\"bold\">{}</text>\n",
                       p.x() - 22, p.y() + 20, name);
  }
  svg += "</g>\n";
}

/// The projected curve as a ribbon per section (width ∝ 1 / view depth) and each section's focal
/// cap as the projection of a disc orthogonal to the curve.
void draw_curve(std::string& svg, const SnakingCurve& c, const CurveMetrics& m, const Camera& cam,
                const ImageSize& image) {
  const ArcLength arc(c.nurbs);
  const double focal = image.height / (2 * std::tan(deg_to_rad(cam.fov_deg) / 2));
  double z_far = 0;
  for (const Vec3& p : c.node_points) z_far = std::max(z_far, cam.view_depth(p));
  const double base = 0.005 * image.height;
  auto width_at = [&](const Vec3& p) {
    return std::min(base * z_far / cam.view_depth(p), 0.06 * image.height);
  };
  svg += "<g id=\"curve\" stroke-linejoin=\"round\">\n";
  for (std::size_t k = 0; k < c.sections.size(); ++k) {
    const int n = 240;
    std::vector<Vec2> left, right;
    for (int j = 0; j <= n; ++j) {
      const double s =
          (c.sections[k].start + (c.sections[k].end - c.sections[k].start) * j / n) * arc.total();
      const auto d = c.nurbs.derivatives(arc.param_at(s), 1);
      const Vec2 p = cam.project(d[0], image);
      const Vec2 q = cam.project(d[0] + d[1].normalized() * 1e-3 * arc.total(), image);
      Vec2 t = q - p;
      t = t.norm() > 0 ? Vec2(t.normalized()) : Vec2(1, 0);
      const Vec2 nrm(-t.y(), t.x());
      const double w = width_at(d[0]) / 2;
      left.push_back(p + w * nrm);
      right.push_back(p - w * nrm);
    }
    std::reverse(right.begin(), right.end());
    left.insert(left.end(), right.begin(), right.end());
    const char* fill = section_palette()[k % section_palette().size()];
    svg += fmt::format(
        "  <polygon id=\"section_{}\" points=\"{}\" fill=\"{}\" stroke=\"#1d2630\" stroke-width=\"0.8\"/>\n",
        k + 1, points_attr(left), fill);
    // Focal cap: a disc of 1.6x the ribbon's half-width, orthogonal to the tangent.
    const auto d = c.nurbs.derivatives(arc.param_at(c.sections[k].end * arc.total()), 1);
    const Vec3 T = d[1].normalized(), N = orthogonal_to(T, cam.true_up()), B = T.cross(N);
    const double radius_world = 1.6 * width_at(d[0]) / 2 * cam.view_depth(d[0]) / focal;
    std::vector<Vec2> disc;
    for (int j = 0; j < 48; ++j) {
      const double a = 2 * kPi * j / 48;
      disc.push_back(cam.project(d[0] + radius_world * (std::cos(a) * N + std::sin(a) * B), image));
    }
    // A cap that faces away from the eye (beyond curve.cap_facing_deg) is outlined red and dashed,
    // its label giving its angle.
    const bool away = k < m.cap_faces.size() && !m.cap_faces[k];
    svg += fmt::format(
        "  <polygon id=\"cap_{}\" points=\"{}\" fill=\"{}\" fill-opacity=\"0.85\" stroke=\"{}\" "
        "stroke-width=\"{}\"{}/>\n",
        k + 1, points_attr(disc), fill, away ? "#d32f2f" : "#1d2630", away ? "2.4" : "1.2",
        away ? " stroke-dasharray=\"5 3\"" : "");
    const Vec2 label = cam.project(d[0], image);
    svg += fmt::format(
        "  <text x=\"{:.2f}\" y=\"{:.2f}\" font-family=\"sans-serif\" font-size=\"14\" font-weight=\"bold\" "
        "fill=\"{}\" stroke=\"#fbfaf7\" stroke-width=\"3\" paint-order=\"stroke\">{}{}</text>\n",
        label.x() + 1.6 * width_at(d[0]) / 2 + 4, label.y() + 5, away ? "#d32f2f" : "#1d2630", k + 1,
        away ? fmt::format(" faces away ({:.0f}°)", m.cap_view_angle_deg[k]) : "");
  }
  svg += "</g>\n";
}

}  // namespace

std::string path_svg(const SnakingCurve& c, const CurveMetrics& m, const Camera& cam,
                     const ImageSize& image) {
  std::string svg = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" viewBox=\"0 0 {0} {1}\">\n"
      "<title>Serpentine snaking path</title>\n"
      "<defs><marker id=\"arrow\" viewBox=\"0 0 10 10\" refX=\"9\" refY=\"5\" markerWidth=\"7\" "
      "markerHeight=\"7\" "
      "orient=\"auto-start-reverse\"><path d=\"M0,0 L10,5 L0,10 z\" fill=\"#d32f2f\"/></marker></defs>\n"
      "<rect id=\"image\" width=\"{0}\" height=\"{1}\" fill=\"#fbfaf7\" stroke=\"#9e9e9e\"/>\n",
      image.width, image.height);
  draw_grid(svg, c.grid);
  draw_curve(svg, c, m, cam, image);
  draw_nodes(svg, c);
  svg += fmt::format(
      "<text id=\"caption\" x=\"16\" y=\"{:.0f}\" font-family=\"sans-serif\" font-size=\"15\" fill=\"#333\">"
      "{}x{} grid · total turn {:.1f}°{} · {} switchback{} across {} · toward viewer {:.0f}% · "
      "caps facing the eye {}/{}</text>\n",
      image.height - 16.0, c.grid.rows, c.grid.cols, rad_to_deg(c.path.total_turn_rad),
      c.path.optimal ? " (optimal)" : "", m.switchbacks, m.switchbacks == 1 ? "" : "s", m.sweep_axis,
      100 * m.toward_viewer, m.caps_facing_camera, c.sections.size());
  return svg + "</svg>\n";
}

}  // namespace serpentine
