// SPDX-License-Identifier: GPL-3.0-or-later
// The report's figures as report.json: the only place the pipeline assembles JSON.
#include "serpentine/pipeline/report.h"

#include <nlohmann/json.hpp>

#include "serpentine/core/assembly.h"
#include "serpentine/exporters/curve_files.h"

namespace serpentine {
namespace {

using nlohmann::json;

json vec3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

json parts_json(const std::vector<PartFigures>& parts) {
  json out = json::array();
  for (const PartFigures& p : parts)
    out.push_back({{"name", p.name},
                   {"material", p.material},
                   {"vertices", p.vertices},
                   {"triangles", p.triangles},
                   {"watertight", p.watertight},
                   {"volume", p.volume}});
  return out;
}

json grid_json(const GridDeformStats& s) {
  return {{"leaves", s.leaves},
          {"voxels_sampled", s.voxels},
          {"sample_seconds", s.sample_seconds},
          {"rebuild_seconds", s.rebuild_seconds}};
}

json deformation_json(const DeformationFigures& d) {
  json fold = json::array();
  for (const FoldOver& f : d.fold_over)
    fold.push_back({{"kind", fold_kind_name(f.kind)},
                    {"s", f.s},
                    {"other_s", f.other_s},
                    {"ratio", f.ratio},
                    {"position", vec3(f.position)},
                    {"remedy", f.remedy}});
  json sections = json::array();
  if (d.mesh_sections) {
    json one = {{"sections", {d.mesh_sections->first, d.mesh_sections->second}},
                {"method", "vertices"},
                {"s0", d.target_s0},
                {"s1", d.target_s1}};
    if (d.mesh) {
      const auto& m = *d.mesh;
      one.update({{"parts", m.parts},
                  {"components", m.components},
                  {"rigid_vertices", m.rigid_vertices},
                  {"branch_vertices", m.branch_vertices},
                  {"far_vertices", m.far_vertices},
                  {"triangles_in", m.triangles_in},
                  {"triangles", m.triangles_out},
                  {"max_edge", m.max_edge},
                  {"scale", m.scale},
                  {"fit", m.fit},
                  {"fit_rounds", m.fit_rounds},
                  {"compared", m.compared},
                  {"flipped_triangles", m.folds.flipped},
                  {"self_intersections_before", m.folds.self_intersections_before},
                  {"self_intersections",
                   m.intersections_counted ? json(m.folds.self_intersections_after) : json(nullptr)}});
    }
    sections.push_back(one);
  }
  for (const DeformedSectionFigures& s : d.sections) {
    json one = grid_json(s.grid);
    one.update({{"section", s.section},
                {"layer", s.layer},
                {"level", s.level},
                {"voxel_size", s.voxel_size},
                {"s0", s.s0},
                {"s1", s.s1},
                {"cap_scale", s.cap_scale},
                {"seconds", s.seconds},
                {"triangles", s.triangles},
                {"watertight", s.watertight}});
    sections.push_back(one);
  }
  json grid = grid_json(d.whole_grid);
  grid["seconds"] = d.grid_seconds;
  grid["voxels_per_second"] = double(d.whole_grid.voxels) / std::max(d.whole_grid.sample_seconds, 1e-9);
  return {
      {"grid_vs_vertex_hausdorff_voxels", d.hausdorff_voxels},
      {"grid_vs_vertex_mean_voxels", d.mean_voxels},
      {"fold_over", fold},
      {"voxel", d.voxel},
      {"source", d.source},
      {"skeleton",
       {{"used", d.skeleton_used},
        {"length", d.skeleton_length},
        {"branches", d.branches},
        {"loops", d.loops},
        {"start", vec3(d.skeleton_start)},
        {"end", vec3(d.skeleton_end)}}},
      {"target",
       {{"s0", d.target_s0},
        {"s1", d.target_s1},
        {"start", vec3(d.target_start)},
        {"tangent", vec3(d.target_tangent)}}},
      {"attached", d.attached},
      {"stretch", d.stretch},
      {"cross_scale", d.cross_scale},
      {"preserve_volume", d.preserve_volume},
      {"roll_deg", d.roll_deg},
      {"volume_ratio", d.volume_ratio},
      {"radius_max", d.radius_max},
      {"grid", grid},
      {"vertices",
       {{"count", d.vertex_count},
        {"seconds", d.vertex_seconds},
        {"vertices_per_second", double(d.vertex_count) / std::max(d.vertex_seconds, 1e-9)}}},
      {"sections", sections},
      {"prepare_seconds", d.prepare_seconds},
      {"seconds", d.seconds},
  };
}

json cross_section_json(const CrossSectionFigures& c) {
  json layers = json::array(), parts = json::array();
  for (const CrossSectionLayerFigures& l : c.layers)
    layers.push_back(
        {{"name", l.name}, {"color", l.color}, {"pixels", l.pixels}, {"outer_radius", l.outer_radius}});
  for (const SweptPartFigures& p : c.parts)
    parts.push_back({{"section", p.section},
                     {"layer", p.layer},
                     {"voxels_sampled", p.voxels_sampled},
                     {"triangles", p.triangles},
                     {"watertight", p.watertight}});
  return {{"image", c.image},           {"width", c.width},
          {"height", c.height},         {"pixel_size", c.pixel_size},
          {"voxel_size", c.voxel_size}, {"roll_deg", c.roll_deg},
          {"layers", layers},           {"parts", parts},
          {"seconds", c.seconds}};
}

}  // namespace

std::vector<PartFigures> part_figures(const Assembly& a) {
  std::vector<PartFigures> out;
  for (const Part& p : a.parts)
    out.push_back({p.name, p.material.name, p.mesh.positions.size(), p.mesh.triangles.size(),
                   inspect_topology(p.mesh, 1e-6).watertight(), signed_volume(p.mesh)});
  return out;
}

void Report::time(const std::string& step, double seconds) {
  for (auto& [name, value] : timings)
    if (name == step) {
      value = seconds;
      return;
    }
  timings.emplace_back(step, seconds);
}

std::string report_json(const Report& r) {
  json volume = nullptr;
  if (!r.volume.empty()) {
    volume = json::object();
    for (const VolumeFigures& v : r.volume)
      volume[v.block] = {{"volume", v.volume},
                         {"dims", v.dims},
                         {"mask_voxels", v.mask_voxels},
                         {"labels", v.labels},
                         {"level", v.level},
                         {"voxel_size", v.voxel_size},
                         {"level_set_voxels", v.level_set_voxels},
                         {"triangles", v.triangles},
                         {"watertight", v.watertight}};
  }
  json render = nullptr;
  if (r.render)
    render = {{"width", r.render->width},
              {"height", r.render->height},
              {"spp", r.render->spp},
              {"seconds", r.render->seconds},
              {"rays", r.render->rays},
              {"rays_per_second", double(r.render->rays) / std::max(r.render->seconds, 1e-9)}};
  json timings = json::object();
  for (const auto& [step, seconds] : r.timings) timings[step] = seconds;
  const ClearanceReport& c = r.tube.clearance;
  const json report = {
      {"scene", r.scene},
      {"curve",
       {{"grid", {r.curve.rows, r.curve.cols}},
        {"path_nodes", r.curve.path_nodes},
        {"total_turn_deg", r.curve.total_turn_deg},
        {"optimal", r.curve.optimal},
        {"length", r.curve.length},
        {"metrics", curve_metrics_json(r.curve.metrics)}}},
      {"tube",
       {{"clearance",
         {{"clear", c.clear()},
          {"min_curvature_ratio", c.min_curvature_ratio},
          {"min_gap_ratio", c.min_gap_ratio},
          {"describe", c.describe()}}},
        {"shrink_factor", r.tube.shrink_factor},
        {"parts", parts_json(r.tube.parts)}}},
      {"volume", volume},
      {"deformation", r.deformation ? deformation_json(*r.deformation) : json(nullptr)},
      {"cross_section", r.cross_section ? cross_section_json(*r.cross_section) : json(nullptr)},
      {"counts", {{"parts", r.parts}, {"vertices", r.vertices}, {"triangles", r.triangles}}},
      {"render", render},
      {"timings", timings},
      {"files", r.files},
  };
  return report.dump(2) + "\n";
}

}  // namespace serpentine
