// SPDX-License-Identifier: GPL-3.0-or-later
#include <nlohmann/json.hpp>

#include "serpentine/core/geometry.h"
#include "serpentine/exporters/curve_files.h"

namespace serpentine {
namespace {
using nlohmann::json;

json arr(const Vec2& v) { return json::array({v.x(), v.y()}); }
json arr(const Vec3& v) { return json::array({v.x(), v.y(), v.z()}); }
json arr(const Cell& c) { return json::array({c.row, c.col}); }

json cap_aim_json(const CapAim& a) {
  json j = {{"turned", a.turned}, {"moved", a.moved}};
  if (a.turned) j["half_length"] = a.half_length, j["bend_radius"] = a.bend_radius;
  if (!a.why_not.empty()) j["why_not"] = a.why_not;
  return j;
}

}  // namespace

json curve_metrics_json(const CurveMetrics& m) {
  return {
      {"snaking", {{"switchbacks", m.switchbacks}, {"sweep_axis", m.sweep_axis}, {"snakes", m.snakes}}},
      {"sweep",
       {{"cells_visited", m.cells_visited},
        {"cells_crossed", m.cells_crossed},
        {"box_covered", m.box_covered}}},
      {"orientation",
       {{"toward_viewer", m.toward_viewer},
        {"cap_view_angle_deg", m.cap_view_angle_deg},
        {"cap_face_deg", m.cap_face_deg},
        {"cap_faces", m.cap_faces},
        {"caps_facing_camera", m.caps_facing_camera}}},
      {"length", m.length},
      {"min_radius_of_curvature", m.min_radius_of_curvature},
      {"node_depths_decreasing", m.node_depths_decreasing},
      {"max_reprojection_error_px", m.max_reprojection_error_px},
  };
}

std::string curve_json(const SnakingCurve& c, const CurveMetrics& m, const Camera& camera,
                       const ImageSize& image) {
  json nodes = json::array(), pixels = json::array(), excluded = json::array(), cps = json::array();
  for (const Cell& n : c.path.nodes) nodes.push_back(arr(n));
  for (const Vec2& p : c.pixels) pixels.push_back(arr(p));
  for (int id = 0; id < c.grid.size(); ++id)
    if (c.grid.excluded[std::size_t(id)]) excluded.push_back(arr(c.grid.cell(id)));
  for (const Vec3& p : c.nurbs.control_points) cps.push_back(arr(p));
  json sections = json::array();
  for (std::size_t k = 0; k < c.sections.size(); ++k) {
    const CurveSection& s = c.sections[k];
    json section = {{"start", s.start}, {"end", s.end}};
    if (k < c.caps.size()) section["cap"] = cap_aim_json(c.caps[k]);
    sections.push_back(section);
  }
  const Box2& b = c.grid.box;
  json doc = {
      {"path",
       {{"nodes", nodes},
        {"pixels", pixels},
        {"total_turn_deg", rad_to_deg(c.path.total_turn_rad)},
        {"optimal", c.path.optimal},
        {"lower_bound_deg", rad_to_deg(c.path.lower_bound_rad)},
        {"method", c.path.method}}},
      {"nurbs",
       {{"degree", c.nurbs.degree},
        {"control_points", cps},
        {"weights", c.nurbs.weights},
        {"knots", c.nurbs.knots},
        {"control_node", c.control_node}}},
      {"sections", sections},
      {"metrics", curve_metrics_json(m)},
      {"grid",
       {{"rows", c.grid.rows},
        {"cols", c.grid.cols},
        {"box", {b.x0, b.y0, b.x1, b.y1}},
        {"start", arr(c.start)},
        {"end", arr(c.end)},
        {"excluded", excluded}}},
      {"depths", c.depths},
      {"camera",
       {{"position", arr(camera.position)},
        {"look_at", arr(camera.look_at)},
        {"up", arr(camera.up)},
        {"fov_deg", camera.fov_deg}}},
      {"image", {{"width", image.width}, {"height", image.height}}},
  };
  return doc.dump(2) + "\n";
}

}  // namespace serpentine
