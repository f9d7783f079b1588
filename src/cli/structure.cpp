// SPDX-License-Identifier: GPL-3.0-or-later
#include "structure.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "pipeline.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/deform/cross_section.h"

namespace serpentine::cli {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

nlohmann::json vec3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

NurbsCurve reversed(const NurbsCurve& c) {
  NurbsCurve r = c;
  std::reverse(r.control_points.begin(), r.control_points.end());
  std::reverse(r.weights.begin(), r.weights.end());
  const double a = c.u_min(), b = c.u_max();
  for (std::size_t i = 0; i < c.knots.size(); ++i) r.knots[i] = a + b - c.knots[c.knots.size() - 1 - i];
  return r;
}

// The structure sections: the first and last index.
std::pair<std::size_t, std::size_t> structure_sections(const Scene& scene) {
  std::size_t first = scene.sections.size(), last = 0;
  for (std::size_t i = 0; i < scene.sections.size(); ++i)
    if (scene.sections[i].source == "structure") first = std::min(first, i), last = i;
  return {first, last};
}

// The focal cap's cross-section scale at arc length s of a section [s0, s1]: 1, widening smoothly
// to `scale` over the section's last quarter (1 outside the section).
double focal_cap(double s, double s0, double s1, double scale) {
  const double ramp = s1 - 0.25 * (s1 - s0);
  if (s < ramp || s > s1) return 1.0;
  const double x = (s - ramp) / (s1 - ramp);
  return 1 + (scale - 1) * x * x * (3 - 2 * x);
}

}  // namespace

StructureSource prepare_structure(const Scene& scene, const Vec3& next_node) {
  const auto t0 = Clock::now();
  const VolumeSurfaceParams& p = *scene.structure;
  StructureSource out;
  const int levels = scene.deform.levels;
  if (!p.mesh.empty()) {
    out.is_mesh = true;
    out.mesh = read_mesh_with_attributes(p.mesh);
    const auto [lo, hi] = bounds(out.mesh);
    out.voxel = p.voxel_size > 0 ? p.voxel_size : (hi - lo).norm() / 128;
    out.level_set = level_set_from_mesh(out.mesh, out.voxel, p.mesh);
    if (p.axis) {
      out.skeleton = clamped_bspline({p.axis->first, p.axis->second}, 1);
    } else {
      out.found = structure_skeleton(out.mesh, nullptr, out.voxel, p.mesh, levels);
      out.skeleton = out.found.curve;
    }
  } else {
    SurfaceSpec spec = surface_spec(p);
    spec.keep_mask = true;
    Surface s = extract_surface(spec, scene.source, "structure.");
    out.mesh = std::move(s.mesh);
    out.level_set = std::move(s.level_set);
    out.voxel = out.level_set.voxel_size();
    out.label_ids = s.label_ids;
    out.table = s.table;
    const bool thinning = scene.deform.skeleton != "mcf";
    out.found = structure_skeleton(out.mesh, thinning ? &*s.mask : nullptr,
                                   s.mask->geometry.spacing.minCoeff(), scene.source, levels);
    out.skeleton = out.found.curve;
    if (out.found.path.branches > 0)
      logger().warn("{}: structure: the skeleton has {} side branches; the main path is laid along the curve",
                    scene.source, out.found.path.branches);
  }
  // Start from the end whose tangent heads more toward the curve's second node (the curve then
  // turns least where it leaves the structure's place), or the other when asked.
  const auto da = out.skeleton.derivatives(out.skeleton.u_min(), 1);
  const auto db = out.skeleton.derivatives(out.skeleton.u_max(), 1);
  const double score_a = da[1].normalized().dot((next_node - da[0]).normalized());
  const double score_b = (-db[1]).normalized().dot((next_node - db[0]).normalized());
  const bool flip = (score_b > score_a) != scene.deform.reverse;
  if (flip) out.skeleton = reversed(out.skeleton);
  out.seconds = since(t0);
  return out;
}

CurveParams attached_curve(const Scene& scene, const StructureSource& source) {
  CurveParams c = scene.curve;
  if (!scene.deform.attach || structure_sections(scene).first != 0) return c;
  const auto d = source.skeleton.derivatives(source.skeleton.u_min(), 1);
  c.start_point = d[0];
  c.start_tangent = d[1].normalized();
  return c;
}

DeformedStructure deform_structure(const Scene& scene, const SnakingCurve& curve,
                                   const StructureSource& source) {
  const auto t0 = Clock::now();
  const VolumeSurfaceParams& p = *scene.structure;
  const auto [first, last] = structure_sections(scene);
  const double length = ArcLength(curve.nurbs).total();
  const double s0 = curve.sections[first].start * length, s1 = curve.sections[last].end * length;

  // Both curves sampled every half voxel (at most 20,000 samples); the curve's frames start from
  // the skeleton's, so the structure does not turn about its axis where it leaves its place.
  const double cell = 8 * source.voxel;  // about the structure's radius: the queries' distance
  const SweepCurve src(source.skeleton, std::max(0.5 * source.voxel, 1e-4), Vec3(0, 0, 1), cell);
  const SweepCurve tgt(curve.nurbs, std::max(0.5 * source.voxel, length / 20000), src.frames().front().normal,
                       cell);
  SweepOptions base;
  base.target_s0 = s0;
  base.target_s1 = s1;
  base.preserve_volume = scene.deform.preserve_volume;
  base.roll_deg = scene.deform.roll_deg;
  const SweepMap whole(src, tgt, base);
  const RadialProfile radius = radial_profile(whole, source.mesh.positions, source.voxel);

  // Focal caps: each structure section widens to its cap scale over its last quarter.
  std::vector<std::array<double, 3>> caps;  // s0, s1, scale
  for (std::size_t k = first; k <= last; ++k)
    caps.push_back(
        {curve.sections[k].start * length, curve.sections[k].end * length, scene.sections[k].cap.scale});
  SweepOptions capped = base;
  capped.profile = [caps](double st) {
    double scale = 1;
    for (const auto& [a, b, c] : caps) scale = std::max(scale, focal_cap(st, a, b, c));
    return scale;
  };
  const SweepMap shown(src, tgt, capped);
  const std::vector<FoldOver> folds = find_fold_overs(shown, [&](double s) { return radius.at(s); });
  for (const FoldOver& f : folds)
    logger().warn("{}: structure: folds over ({}) at arc length {:.1f}: {}", scene.source, f.kind, f.s,
                  f.remedy);

  DeformedStructure out;
  // The whole structure both ways, without caps, for the agreement.
  auto t = Clock::now();
  GridDeformStats whole_stats;
  LevelSet whole_grid =
      deform_level_set(source.level_set, whole, grid_options_for(whole, radius, source.voxel), &whole_stats);
  out.grid_mesh = mesh_level_set(whole_grid);
  const double grid_s = since(t);
  t = Clock::now();
  out.vertex_mesh = deform_vertices(source.mesh, whole);
  const double vertex_s = since(t);
  const SurfaceDistance agree = compare_surfaces(whole_grid, out.grid_mesh, out.vertex_mesh, source.voxel);
  logger().info(
      "structure deformed: stretch {:.2f}, grid and vertices agree within {:.2f} voxels ({:.2f} mean)",
      whole.stretch(), agree.hausdorff / source.voxel, agree.mean / source.voxel);

  // The sections.
  Material material;
  material.name = "structure";
  material.base_color = kStructureColor;
  if (source.label_ids.size() == 1)
    if (auto it = source.table.find(source.label_ids.front()); it != source.table.end()) {
      material.name = it->second.name;
      material.base_color = srgb_to_linear(it->second.color[0], it->second.color[1], it->second.color[2]);
    }
  if (p.color) material.base_color = *p.color;
  material.base_color.a = p.opacity;
  nlohmann::json sections = nlohmann::json::array();
  if (source.is_mesh) {
    // The user's mesh, vertex-deformed with its UVs, over all the structure sections.
    out.parts.push_back({"structure", out.vertex_mesh, material});
    out.grids.push_back(std::move(whole_grid));
    out.grids.back().set_name("structure_deformed");
    sections.push_back({{"sections", {first, last}}, {"method", "vertices"}, {"s0", s0}, {"s1", s1}});
  } else {
    // The layers: the structure as one, or (deform.strip_labels) each of its labels, outermost
    // first, section j showing them from its j-th (or its strip) inward.
    struct Layer {
      std::string name;
      std::vector<std::string> labels;
      Material material;
    };
    std::vector<Layer> layers;
    if (scene.deform.strip_labels) {
      for (std::size_t i = 0; i < p.labels.size(); ++i) {
        Layer l{p.labels[i], {p.labels[i]}, material};
        const int id = source.label_ids[i];
        l.material.name = l.name;
        if (auto it = source.table.find(id); it != source.table.end()) {
          l.name = l.material.name = it->second.name;
          l.material.base_color =
              srgb_to_linear(it->second.color[0], it->second.color[1], it->second.color[2]);
          l.material.base_color.a = p.opacity;
        }
        layers.push_back(std::move(l));
      }
    } else {
      layers.push_back({"structure", p.labels, material});
    }
    std::map<std::pair<int, std::size_t>, LevelSet> cache;  // (level, layer)
    auto layer_grid = [&](int level, std::size_t i) -> const LevelSet& {
      if (!scene.deform.strip_labels && level == p.level) return source.level_set;
      auto it = cache.find({level, i});
      if (it == cache.end()) {
        SurfaceSpec spec = surface_spec(p);
        spec.level = level;
        spec.labels = layers[i].labels;
        it = cache
                 .emplace(std::make_pair(level, i),
                          extract_surface(spec, scene.source, "structure.").level_set)
                 .first;
      }
      return it->second;
    };
    for (std::size_t k = first; k <= last; ++k) {
      const int level = scene.sections[k].level.value_or(p.level + int(last - k));
      const std::size_t strip =
          scene.deform.strip_labels
              ? std::size_t(scene.sections[k].strip.value_or(int(std::min(k - first, layers.size() - 1))))
              : 0;
      if (strip >= layers.size())
        throw InputError(scene.source, fmt::format("sections[{}].strip", k),
                         fmt::format("fewer than the structure's {} labels expected", layers.size()));
      const double a = curve.sections[k].start * length, b = curve.sections[k].end * length;
      for (std::size_t i = strip; i < layers.size(); ++i) {
        t = Clock::now();
        const LevelSet& grid = layer_grid(level, i);
        const double h = grid.voxel_size();
        GridDeformOptions o = grid_options_for(shown, radius, h);
        // Only this section's stretch, cut flat where it meets the next (and the previous) section.
        if (k > first) o.s_min = std::max(o.s_min, a - 2 * h);
        o.s_max = std::min(o.s_max, b + 2 * h);
        o.clip = std::make_pair(k > first ? a : -std::numeric_limits<double>::infinity(), b);
        GridDeformStats stats;
        LevelSet deformed = deform_level_set(grid, shown, o, &stats);
        deformed.set_name(fmt::format("section_{}_{}", k + 1, layers[i].name));
        Part part{fmt::format("section_{}/{}", k + 1, layers[i].name), mesh_level_set(deformed),
                  layers[i].material};
        const MeshTopology topo = inspect_topology(part.mesh, 1e-6);
        sections.push_back({{"section", k},
                            {"layer", layers[i].name},
                            {"level", level},
                            {"voxel_size", h},
                            {"s0", a},
                            {"s1", b},
                            {"cap_scale", scene.sections[k].cap.scale},
                            {"leaves", stats.leaves},
                            {"voxels_sampled", stats.voxels},
                            {"sample_seconds", stats.sample_seconds},
                            {"rebuild_seconds", stats.rebuild_seconds},
                            {"seconds", since(t)},
                            {"triangles", part.mesh.triangles.size()},
                            {"watertight", topo.watertight()}});
        logger().info("section {}: {} at level {} ({} voxels sampled, {} triangles)", k + 1, layers[i].name,
                      level, stats.voxels, part.mesh.triangles.size());
        out.parts.push_back(std::move(part));
        out.grids.push_back(std::move(deformed));
      }
    }
  }

  nlohmann::json fold = nlohmann::json::array();
  for (const FoldOver& f : folds)
    fold.push_back({{"kind", f.kind},
                    {"s", f.s},
                    {"other_s", f.other_s},
                    {"ratio", f.ratio},
                    {"position", vec3(f.position)},
                    {"remedy", f.remedy}});
  const Frame start = tgt.at(s0);
  out.report = {
      {"grid_vs_vertex_hausdorff_voxels", agree.hausdorff / source.voxel},
      {"grid_vs_vertex_mean_voxels", agree.mean / source.voxel},
      {"fold_over", fold},
      {"voxel", source.voxel},
      {"source", source.is_mesh ? p.mesh : p.volume},
      {"skeleton",
       {{"used", source.is_mesh && p.axis ? "axis" : source.found.used},
        {"length", src.length()},
        {"branches", source.found.path.branches},
        {"loops", source.found.path.loops},
        {"start", vec3(src.frames().front().origin)},
        {"end", vec3(src.frames().back().origin)}}},
      {"target", {{"s0", s0}, {"s1", s1}, {"start", vec3(start.origin)}, {"tangent", vec3(start.tangent)}}},
      {"attached", scene.deform.attach && first == 0},
      {"stretch", whole.stretch()},
      {"cross_scale", whole.cross_scale()},
      {"preserve_volume", scene.deform.preserve_volume},
      {"roll_deg", scene.deform.roll_deg},
      {"volume_ratio", signed_volume(out.vertex_mesh) / signed_volume(source.mesh)},
      {"radius_max", radius.r_max},
      {"grid",
       {{"leaves", whole_stats.leaves},
        {"voxels_sampled", whole_stats.voxels},
        {"sample_seconds", whole_stats.sample_seconds},
        {"rebuild_seconds", whole_stats.rebuild_seconds},
        {"seconds", grid_s},
        {"voxels_per_second", double(whole_stats.voxels) / std::max(whole_stats.sample_seconds, 1e-9)}}},
      {"vertices",
       {{"count", source.mesh.positions.size()},
        {"seconds", vertex_s},
        {"vertices_per_second", double(source.mesh.positions.size()) / std::max(vertex_s, 1e-9)}}},
      {"sections", sections},
      {"prepare_seconds", source.seconds},
      {"seconds", since(t0)},
  };
  return out;
}

SweptSections sweep_image_sections(const Scene& scene, const SnakingCurve& curve) {
  const auto t0 = Clock::now();
  const CrossSectionParams& p = *scene.cross_section;
  const CrossSection image = read_cross_section(p.image, p.pixel_size);
  const std::size_t n = image.layers.size();
  if (!scene.layers.empty() && scene.layers.size() != n)
    throw InputError(scene.source, "layers",
                     fmt::format("as many layers as {} has colours ({}, outermost first) expected, got {}",
                                 p.image, n, scene.layers.size()));
  const double length = ArcLength(curve.nurbs).total();
  const double h = p.voxel_size > 0 ? p.voxel_size : p.pixel_size;
  const SweepCurve target(curve.nurbs, std::max(0.5 * h, length / 20000), Vec3(0, 0, 1), 8 * h);
  // The roll grows over the image sections; each section widens to its cap over its last quarter.
  double r0 = length, r1 = 0;
  for (std::size_t k = 0; k < scene.sections.size(); ++k)
    if (scene.sections[k].source == "image")
      r0 = std::min(r0, curve.sections[k].start * length), r1 = std::max(r1, curve.sections[k].end * length);
  const double roll = deg_to_rad(p.roll_deg);
  auto roll_at = [=](double s) { return roll * (s - r0) / std::max(r1 - r0, 1e-12); };
  SweptSections out;
  nlohmann::json sections = nlohmann::json::array(), layers = nlohmann::json::array();
  for (std::size_t i = 0; i < n; ++i)
    layers.push_back({{"name", scene.layers.empty() ? fmt::format("layer_{}", i + 1) : scene.layers[i].name},
                      {"color", image.layers[i].hex},
                      {"pixels", image.layers[i].pixels},
                      {"outer_radius", image.layers[i].outer_radius}});
  int j = 0;
  for (std::size_t k = 0; k < scene.sections.size(); ++k) {
    const SectionParams& sp = scene.sections[k];
    if (sp.source != "image") continue;
    const std::size_t strip = std::size_t(sp.strip.value_or(std::min(j++, int(n) - 1)));
    if (strip >= n)
      throw InputError(scene.source, fmt::format("sections[{}].strip", k),
                       fmt::format("fewer than the {} layers of {} expected", n, p.image));
    const double a = curve.sections[k].start * length, b = curve.sections[k].end * length;
    const double scale = sp.cap.scale;
    auto profile = [=](double s) { return focal_cap(s, a, b, scale); };
    for (std::size_t i = strip; i < n; ++i) {
      GridDeformOptions o;
      o.reach = image.layers[i].outer_radius * scale + 4 * h;
      o.s_min = a - 2 * h;
      o.s_max = b + 2 * h;
      o.clip = std::make_pair(a, b);
      GridDeformStats stats;
      LevelSet grid = sweep_cross_section(image, i, target, profile, roll_at, h, o, &stats);
      const std::string name = layers[i]["name"];
      grid.set_name(fmt::format("section_{}_{}", k + 1, name));
      Part part;
      part.name = fmt::format("section_{}/{}", k + 1, name);
      if (scene.layers.empty()) {
        part.material.name = name;
        part.material.base_color = image.layers[i].color;
      } else {
        part.material = scene.layers[i].material;
      }
      part.mesh = mesh_level_set(grid, p.adaptivity);
      sections.push_back({{"section", k},
                          {"layer", name},
                          {"voxels_sampled", stats.voxels},
                          {"triangles", part.mesh.triangles.size()},
                          {"watertight", inspect_topology(part.mesh, 1e-6).watertight()}});
      out.parts.push_back(std::move(part));
      out.grids.push_back(std::move(grid));
    }
  }
  out.report = {{"image", p.image},           {"width", image.width}, {"height", image.height},
                {"pixel_size", p.pixel_size}, {"voxel_size", h},      {"roll_deg", p.roll_deg},
                {"layers", layers},           {"parts", sections},    {"seconds", since(t0)}};
  logger().info("cross-section {}: {} layers swept into {} parts", p.image, n, out.parts.size());
  return out;
}

}  // namespace serpentine::cli
