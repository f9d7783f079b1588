// SPDX-License-Identifier: GPL-3.0-or-later
#include "pipeline.h"

#include "structure.h"

#include <fmt/format.h>

#include <chrono>
#include <nlohmann/json.hpp>

#include "demo_scene.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/curve/metrics.h"
#include "serpentine/exporters/curve_files.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/exporters/obj.h"
#include "serpentine/exporters/png.h"
#include "serpentine/model/assembly.h"
#include "serpentine/render/still.h"
#include "serpentine/volume/volume_io.h"

namespace serpentine::cli {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

nlohmann::json parts_report(const Assembly& a) {
  nlohmann::json parts = nlohmann::json::array();
  for (const Part& p : a.parts) {
    const MeshTopology t = inspect_topology(p.mesh, 1e-6);
    parts.push_back({{"name", p.name},
                     {"material", p.material.name},
                     {"vertices", p.mesh.positions.size()},
                     {"triangles", p.mesh.triangles.size()},
                     {"watertight", t.watertight()},
                     {"volume", signed_volume(p.mesh)}});
  }
  return parts;
}

}  // namespace

const char* demo_scene_text() { return kDemoScene; }

SurfaceSpec surface_spec(const VolumeSurfaceParams& p) {
  SurfaceSpec s;
  s.volume = p.volume;
  if (!p.label_file.empty()) s.label_file = p.label_file;
  if (!p.label_table.empty()) s.label_table = p.label_table;
  s.labels = p.labels;
  s.range = p.range;
  s.iso = p.iso;
  if (p.box)
    s.box = Box3{Vec3((*p.box)[0], (*p.box)[1], (*p.box)[2]), Vec3((*p.box)[3], (*p.box)[4], (*p.box)[5]),
                 p.box_voxels};
  s.level = p.level;
  s.level_set.voxel_size = p.voxel_size;
  s.level_set.smoothing = p.smoothing;
  s.adaptivity = p.adaptivity;
  return s;
}

SculptResult apply_sculpt(const Scene& scene) {
  const SculptParams& p = *scene.sculpt;
  auto labels = std::make_unique<Volume>(read_volume(p.volume));
  if (!integer_valued(*labels))
    throw InputError(p.volume, "data",
                     "a label volume (integer values) expected to sculpt under a constraint");
  RadiationParams rp;
  rp.radius = p.radius, rp.threshold = p.threshold, rp.cutoff = p.cutoff;
  SculptGrid grid(labels->geometry, rp, SculptConstraint{p.forbidden, p.only}, labels.get());
  // The drill's material: every voxel whose label is not empty space.
  Volume material = *labels;
  for (float& v : material.values)
    v = std::find(p.background.begin(), p.background.end(), int(v)) == p.background.end() ? 1.0f : 0.0f;
  if (!p.grid.empty()) grid.load_vdb(p.grid);
  SculptResult r{std::move(labels), std::move(grid), Volume{}, 0, p.smoothing};
  for (const SculptStrokeParams& s : p.strokes) {
    ToolStroke stroke;
    stroke.tool = s.tool == "peel" ? Tool::peel : s.tool == "laser" ? Tool::laser : Tool::drill;
    stroke.path_px = s.path;
    stroke.polygon_px = s.polygon;
    stroke.centre_px = s.center;
    stroke.radius_px = s.radius_px;
    stroke.depth = s.depth;
    stroke.layer_spacing = s.layer_spacing;
    const std::vector<Vec3> points = tool_points(material, r.grid, scene.camera, scene.image, stroke);
    r.grid.radiate(points);
    r.points += points.size();
  }
  r.removed = r.grid.removed_mask();
  return r;
}

Part surface_part(const Surface& surface, const std::string& name, const std::optional<Color>& color,
                  const Color& fallback) {
  Part part;
  part.name = part.material.name = name;
  part.mesh = surface.mesh;
  part.material.base_color = fallback;
  if (surface.label_ids.size() == 1) {
    if (auto it = surface.table.find(surface.label_ids.front()); it != surface.table.end()) {
      part.material.name = it->second.name;
      const auto& c = it->second.color;
      part.material.base_color = srgb_to_linear(c[0], c[1], c[2]);
    }
  }
  if (color) part.material.base_color = *color;
  return part;
}

void add_model_files(OutputSet& out, const Assembly& a, const std::filesystem::path& dir,
                     const std::string& stem, const ModelFormats& formats, const std::string& glb) {
  if (formats.gltf) {
    const GltfFiles g = write_gltf(a, stem + ".bin");
    out.add(dir / (stem + ".gltf"), g.json);
    out.add(dir / (stem + ".bin"), g.bin);
  }
  if (formats.glb) out.add(dir / (stem + ".glb"), glb.empty() ? write_glb(a) : glb);
  if (formats.obj) {
    const ObjFiles o = write_obj(a, stem + ".mtl");
    out.add(dir / (stem + ".obj"), o.obj);
    out.add(dir / (stem + ".mtl"), o.mtl);
  }
}

void run_scene(const Scene& scene, const std::filesystem::path& dir, const std::string& base,
               bool deform_only) {
  const auto t_start = Clock::now();
  nlohmann::json timings;
  if (deform_only && !scene.has_sections("structure"))
    throw InputError(scene.source, "sections", "a section whose source is \"structure\" expected to deform");
  // Step 1: the structure's surface and skeleton, when sections lay it along the curve (the curve
  // starts where its skeleton does); then the snaking curve.
  auto t = Clock::now();
  std::optional<StructureSource> structure;
  SnakingCurve curve;
  Progress path_progress("path", path_progress_steps(scene.curve.rows * scene.curve.cols));
  if (scene.has_sections("structure")) {
    const SnakingCurve planned = make_scene_curve(scene, &path_progress);
    const auto t_structure = Clock::now();
    structure = prepare_structure(
        scene, planned.node_points[std::min<std::size_t>(1, planned.node_points.size() - 1)]);
    timings["structure_s"] = structure->seconds;
    Scene attached = scene;
    attached.curve = attached_curve(scene, *structure);
    attached.curve.known_path = planned.path;  // the same grid: the path is not searched again
    curve = make_scene_curve(attached);
    t += Clock::now() - t_structure;  // curve_s: the curve's own time
  } else {
    curve = make_scene_curve(scene, &path_progress);
  }
  const CurveMetrics metrics = measure_curve(curve, scene.camera, scene.image);
  timings["curve_s"] = since(t);
  logger().info("{}x{} grid: total turn {:.1f} deg ({}), {} switchbacks, {:.0f}% toward the viewer",
                curve.grid.rows, curve.grid.cols, rad_to_deg(curve.path.total_turn_rad),
                optimality_text(curve.path), metrics.switchbacks, 100 * metrics.toward_viewer);
  // Step 2: the tubes (of the tube sections).
  t = Clock::now();
  Scene tube_scene = scene;
  if (deform_only)  // no tubes: the assembly keeps the curve line and the camera only
    for (SectionParams& sp : tube_scene.sections) sp.source = "structure";
  const TubeAssembly tubes = make_tube_assembly(tube_scene, curve);
  Assembly a = tubes.assembly;
  timings["tube_s"] = since(t);
  logger().info("{} parts, {} triangles; clearance: {}", a.parts.size(), a.triangle_count(),
                tubes.clearance.describe());
  // Step 2b: the structure laid along its sections, both ways.
  std::optional<DeformedStructure> deformed;
  if (structure) {
    t = Clock::now();
    deformed = deform_structure(scene, curve, *structure);
    for (const Part& part : deformed->parts) a.parts.push_back(part);
    timings["deform_s"] = since(t);
  }
  // Step 2b': the cross-section image swept along its sections.
  std::optional<SweptSections> swept;
  if (!deform_only && scene.has_sections("image")) {  // the parser made sure of cross_section
    t = Clock::now();
    swept = sweep_image_sections(scene, curve);
    for (const Part& part : swept->parts) a.parts.push_back(part);
    timings["cross_section_s"] = since(t);
  }
  // Step 2c: the context (and the structure, when no section takes it) from the volume, in the
  // volume's world coordinates.
  t = Clock::now();
  nlohmann::json volume_report = nullptr;
  std::vector<Surface> surfaces;
  if (!deform_only && ((scene.structure && !structure) || scene.context)) {
    volume_report = nlohmann::json::object();
    const std::pair<const char*, const std::optional<VolumeSurfaceParams>*> blocks[] = {
        {"structure", &scene.structure}, {"context", &scene.context}};
    std::optional<SculptResult> sculpted;
    if (scene.sculpt && scene.context) {
      sculpted = apply_sculpt(scene);
      logger().info("sculpt: {} strokes, {} points, {} voxels removed", scene.sculpt->strokes.size(),
                    sculpted->points,
                    std::count(sculpted->removed.values.begin(), sculpted->removed.values.end(), 1.0f));
    }
    for (const auto& [name, params] : blocks) {
      if (!*params || (structure && std::string(name) == "structure")) continue;
      SurfaceSpec spec = surface_spec(**params);
      if (sculpted && std::string(name) == "context") sculpted->cut(spec);
      Surface s = extract_surface(spec, scene.source, std::string(name) + ".");
      const Color fallback = std::string(name) == "structure" ? kStructureColor : kContextColor;
      a.parts.push_back(surface_part(s, name, (*params)->color, fallback));
      a.parts.back().material.base_color.a = (*params)->opacity;
      const MeshTopology topo = inspect_topology(s.mesh);
      volume_report[name] = {{"volume", spec.volume.string()},
                             {"dims", s.grid.dims},
                             {"mask_voxels", s.mask_voxels},
                             {"labels", s.label_ids},
                             {"level", spec.level},
                             {"voxel_size", s.level_set.voxel_size()},
                             {"level_set_voxels", s.level_set.active_voxels()},
                             {"triangles", s.mesh.triangles.size()},
                             {"watertight", topo.watertight()}};
      logger().info("{}: {} mask voxels, {} triangles", name, s.mask_voxels, s.mesh.triangles.size());
      surfaces.push_back(std::move(s));
    }
    timings["volume_s"] = since(t);
  }
  // Step 3: the files, in memory.
  t = Clock::now();
  OutputSet out;
  // The still is rendered from these GLB bytes, so they are made whenever either needs them.
  const std::string glb = scene.output.glb || scene.output.still ? write_glb(a) : std::string();
  add_model_files(out, a, dir, base, {scene.output.gltf, scene.output.glb, scene.output.obj}, glb);
  out.add(dir / "path.svg", path_svg(curve, metrics, scene.camera, scene.image));
  std::vector<const LevelSet*> grids;
  for (const Surface& s : surfaces) grids.push_back(&s.level_set);
  if (swept)
    for (const LevelSet& g : swept->grids) grids.push_back(&g);
  if (deformed) {
    for (const LevelSet& g : deformed->grids) grids.push_back(&g);
    for (const auto& [stem, mesh] : {std::pair{"deformed_grid", &deformed->grid_mesh},
                                     std::pair{"deformed_vertices", &deformed->vertex_mesh}}) {
      Assembly one;
      Part part{stem, *mesh, {}};
      part.material.name = stem;
      part.material.base_color = kStructureColor;
      one.parts.push_back(std::move(part));
      add_model_files(out, one, dir, stem, {false, false, true});
    }
  }
  if (!grids.empty()) out.add(dir / (base + ".vdb"), encode_vdb(grids));
  timings["export_s"] = since(t);
  // Step 4: the still, from the glTF model exactly as written.
  nlohmann::json render;
  if (scene.output.still) {
    const Assembly written = read_gltf_bytes(glb, base + ".glb");
    StillOptions so;
    so.width = scene.image.width;
    so.height = scene.image.height;
    so.spp = scene.output.spp;
    StillStats stats;
    Progress progress("render", std::size_t(so.height));
    const RgbaImage img = render_still(written, so, &stats, &progress);
    progress.finish();
    out.add(dir / (base + ".png"), encode_png(img));
    render = {{"width", so.width},  {"height", so.height},
              {"spp", so.spp},      {"seconds", stats.seconds},
              {"rays", stats.rays}, {"rays_per_second", double(stats.rays) / std::max(stats.seconds, 1e-9)}};
    timings["render_s"] = stats.seconds;
    logger().info("still {}x{} at {} spp: {:.2f} s, {:.1f} Mrays/s", so.width, so.height, so.spp,
                  stats.seconds, double(stats.rays) / stats.seconds / 1e6);
  }
  // Step 5: the report, then everything at once.
  timings["total_s"] = since(t_start);
  nlohmann::json files = nlohmann::json::array();
  for (const auto& p : out.paths()) files.push_back(p.filename().string());
  files.push_back("report.json");
  nlohmann::json report = {
      {"scene", scene.source},
      {"curve",
       {{"grid", {curve.grid.rows, curve.grid.cols}},
        {"path_nodes", curve.path.nodes.size()},
        {"total_turn_deg", rad_to_deg(curve.path.total_turn_rad)},
        {"optimal", curve.path.optimal},
        {"length", metrics.length},
        {"metrics", curve_metrics_json(metrics)}}},
      {"tube",
       {{"clearance",
         {{"clear", tubes.clearance.clear()},
          {"min_curvature_ratio", tubes.clearance.min_curvature_ratio},
          {"min_gap_ratio", tubes.clearance.min_gap_ratio},
          {"describe", tubes.clearance.describe()}}},
        {"shrink_factor", tubes.shrink_factor},
        {"parts", parts_report(tubes.assembly)}}},
      {"volume", volume_report},
      {"deformation", deformed ? deformed->report : nlohmann::json(nullptr)},
      {"cross_section", swept ? swept->report : nlohmann::json(nullptr)},
      {"counts",
       {{"parts", a.parts.size()}, {"vertices", a.vertex_count()}, {"triangles", a.triangle_count()}}},
      {"render", render},
      {"timings", timings},
      {"files", files},
  };
  out.add(dir / "report.json", report.dump(2) + "\n");
  out.commit();
  for (const auto& p : out.paths()) logger().info("wrote {}", p.string());
}

}  // namespace serpentine::cli
