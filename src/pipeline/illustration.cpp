// SPDX-License-Identifier: GPL-3.0-or-later
// The scene pipeline: the steps in order, then the files (docs/architecture.md, "The pipeline").
#include "serpentine/pipeline/illustration.h"

#include <tbb/task_group.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/exporters/curve_files.h"
#include "serpentine/exporters/gltf.h"
#include "serpentine/exporters/obj.h"
#include "serpentine/exporters/png.h"
#include "serpentine/model/assembly.h"
#include "serpentine/pipeline/steps.h"
#include "serpentine/render/still.h"

namespace serpentine {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

// The volume surfaces of the scene's structure (when no section takes it) and context, the context
// sculpted first when the scene sculpts; in the volume's world coordinates.
void add_volume_surfaces(const Scene& scene, bool structure_deformed, Illustration& ill) {
  std::optional<SculptResult> sculpted;
  if (scene.sculpt && scene.context) {
    sculpted = apply_sculpt(*scene.sculpt, scene.camera, scene.image);
    logger().info("sculpt: {} strokes, {} points, {} voxels removed", scene.sculpt->strokes.size(),
                  sculpted->points,
                  std::count(sculpted->removed.values.begin(), sculpted->removed.values.end(), 1.0f));
  }
  const std::pair<const char*, const std::optional<VolumeSurfaceParams>*> blocks[] = {
      {"structure", &scene.structure}, {"context", &scene.context}};
  for (const auto& [name, params] : blocks) {
    const std::string block = name;
    if (!*params || (structure_deformed && block == "structure")) continue;
    if (!(*params)->mesh.empty()) {
      // A mesh as context (or as a structure no section takes): in place, its materials seen through.
      const Assembly mesh = read_scene_mesh((*params)->mesh, (*params)->mesh_mm_per_unit);
      for (Part part : mesh.parts) {
        if ((*params)->color) part.material.base_color = *(*params)->color;
        if (part.material.name.empty()) part.material.name = block;
        part.material.base_color.a *= (*params)->opacity;
        part.name = block + "/" + part.name;
        ill.assembly.add_part(std::move(part), mesh.textures);
      }
      logger().info("{}: {} parts from {}", block, mesh.parts.size(), (*params)->mesh);
      continue;
    }
    SurfaceSpec spec = surface_spec(**params);
    if (sculpted && block == "context") sculpted->cut(spec);
    Surface s = extract_surface(spec, scene.source, block + ".");
    const Color fallback = block == "structure" ? kStructureColor : kContextColor;
    ill.assembly.parts.push_back(surface_part(s, block, (*params)->color, fallback));
    ill.assembly.parts.back().material.base_color.a = (*params)->opacity;
    VolumeFigures f;
    f.block = block;
    f.volume = spec.volume.string();
    f.dims = s.grid.dims;
    f.mask_voxels = s.mask_voxels;
    f.labels = s.label_ids;
    f.level = spec.level;
    f.voxel_size = s.level_set.voxel_size();
    f.level_set_voxels = s.level_set.active_voxels();
    f.triangles = s.mesh.triangles.size();
    f.watertight = inspect_topology(s.mesh).watertight();
    ill.report.volume.push_back(f);
    logger().info("{}: {} mask voxels, {} triangles", block, s.mask_voxels, s.mesh.triangles.size());
    ill.grids.push_back(std::move(s.level_set));
  }
}

/// The field of view, degrees, in which what was built fills the frame with a margin, from the
/// camera's eye and direction (docs/scene.md, `output.still.frame`): narrowed, or widened up to 1.5
/// times where the context reaches out of the scene's frame.
double fitted_fov_deg(const Assembly& a) {
  const Camera& c = a.camera;
  const Vec3 f = c.forward(), r = c.right(), u = c.true_up();
  const double t = std::tan(deg_to_rad(c.fov_deg) / 2), aspect = double(a.image.width) / a.image.height;
  double reach = 0;  // the farthest point from the image centre, in half frames
  auto see = [&](const Vec3& p) {
    const Vec3 d = p - c.position;
    const double z = d.dot(f);
    if (!(z > 0)) return;
    reach = std::max({reach, std::abs(d.dot(r)) / (z * t * aspect), std::abs(d.dot(u)) / (z * t)});
  };
  for (const Part& part : a.parts)
    for (const Vec3& p : part.mesh.positions) see(p);
  for (const Line& line : a.lines)
    for (const Vec3& p : line.points) see(p);
  if (!(reach > 0)) return c.fov_deg;
  constexpr double kMargin = 1.06;
  return rad_to_deg(2 * std::atan(t * std::clamp(kMargin * reach, 0.05, 1.5)));
}

}  // namespace

void warn_caps(const std::string& scene_file, const SnakingCurve& c, const CurveMetrics& m) {
  for (std::size_t k = 0; k < c.caps.size(); ++k) {
    const CapAim& cap = c.caps[k];
    if (!m.cap_faces[k])
      logger().warn(
          "{}: curve: the cap of sections[{}] faces away from the eye ({:.0f} deg, its face {:.0f} deg; "
          "at most {:.0f} and {:.0f}): {}",
          scene_file, k, m.cap_view_angle_deg[k], m.cap_face_deg[k], c.cap_facing_deg, kCapFaceLimitDeg,
          cap.why_not);
  }
}

Illustration build_illustration(const Scene& scene, const BuildOptions& options, Progress* progress) {
  const auto t_start = Clock::now();
  const bool deform_only = options.deform_only;
  if (deform_only && !scene.has_sections(SectionSource::structure))
    throw InputError(scene.source, "sections", "a section whose source is \"structure\" expected to deform");
  Illustration ill;
  Report& report = ill.report;
  report.scene = scene.source;
  ill.output = scene.output;

  // Step 1: the path, solved once; the structure's surface and skeleton when sections lay it along
  // the curve (the curve then starts where its skeleton does); the snaking curve.
  auto t = Clock::now();
  const PathResult path = solve_scene_path(scene, progress);
  std::optional<StructureSource> structure;
  if (scene.has_sections(SectionSource::structure)) {
    const SnakingCurve planned = make_scene_curve(scene, scene.curve, path);
    const auto t_structure = Clock::now();
    const Activity shown("structure: surface and skeleton");
    structure =
        prepare_structure(*scene.structure, scene.deform, scene.source,
                          planned.node_points[std::min<std::size_t>(1, planned.node_points.size() - 1)]);
    report.time("structure_s", structure->seconds);
    ill.curve =
        make_scene_curve(scene, attached_curve(scene.curve, scene.sections, scene.deform, *structure), path);
    t += Clock::now() - t_structure;  // curve_s: the curve's own time
  } else {
    const Activity shown("curve");
    ill.curve = make_scene_curve(scene, scene.curve, path);
  }
  const SnakingCurve& curve = ill.curve;
  ill.metrics = measure_curve(curve, scene.camera, scene.image);
  report.time("curve_s", since(t));
  warn_caps(scene.source, curve, ill.metrics);
  logger().info("{}x{} grid: total turn {:.1f} deg ({}), {} switchbacks, {:.0f}% toward the viewer",
                curve.grid.rows, curve.grid.cols, rad_to_deg(curve.path.total_turn_rad),
                optimality_text(curve.path), ill.metrics.switchbacks, 100 * ill.metrics.toward_viewer);
  report.curve = {curve.grid.rows,
                  curve.grid.cols,
                  curve.path.nodes.size(),
                  rad_to_deg(curve.path.total_turn_rad),
                  curve.path.optimal,
                  ill.metrics.length,
                  ill.metrics};

  // Step 2: the tubes of the tube sections (none for the deform stage alone: the assembly keeps the
  // curve line and the camera).
  t = Clock::now();
  Scene tube_scene = scene;
  if (deform_only)
    for (SectionParams& sp : tube_scene.sections) sp.source = SectionSource::structure;
  const TubeAssembly tubes = [&] {
    const Activity shown("tubes");
    return make_tube_assembly(tube_scene, curve);
  }();
  ill.assembly = tubes.assembly;
  Assembly& a = ill.assembly;
  report.time("tube_s", since(t));
  logger().info("{} parts, {} triangles; clearance: {}", a.parts.size(), a.triangle_count(),
                tubes.clearance.describe());
  report.tube = {tubes.clearance, tubes.shrink_factor, part_figures(tubes.assembly)};

  // Step 3: the structure laid along its sections, both ways; the cross-section image swept along
  // its sections.
  std::vector<LevelSet> section_grids;
  if (structure) {
    t = Clock::now();
    const Activity shown("deform the structure");
    DeformedStructure d =
        deform_structure(*structure, curve, scene.sections, *scene.structure, scene.deform, scene.source);
    for (Part& part : d.parts) a.add_part(std::move(part), structure->textures);
    // The asset's parts structure.node did not pick: context, in place, as they came.
    if (!deform_only)
      for (const Part& part : structure->context) a.add_part(part, structure->textures);
    for (LevelSet& g : d.grids) section_grids.push_back(std::move(g));
    if (!d.grid_mesh.triangles.empty()) ill.deformed_grid = std::move(d.grid_mesh);
    ill.deformed_vertices = std::move(d.vertex_mesh);
    report.deformation = std::move(d.report);
    report.time("deform_s", since(t));
  }
  std::vector<LevelSet> swept_grids;
  if (!deform_only && scene.has_sections(SectionSource::image)) {  // the parser made sure of cross_section
    t = Clock::now();
    const Activity shown("sweep the cross-section");
    SweptSections swept =
        sweep_image_sections(*scene.cross_section, scene.layers, scene.sections, curve, scene.source);
    for (Part& part : swept.parts) a.parts.push_back(std::move(part));
    for (LevelSet& g : swept.grids) swept_grids.push_back(std::move(g));
    report.cross_section = std::move(swept.report);
    report.time("cross_section_s", since(t));
  }

  // Step 4: the context (and the structure, when no section takes it) from the volume.
  if (!deform_only && ((scene.structure && !structure) || scene.context)) {
    t = Clock::now();
    const Activity shown("surfaces from the volume");
    add_volume_surfaces(scene, structure.has_value(), ill);
    report.time("volume_s", since(t));
  }
  // The .vdb holds the surfaces' level sets, then the swept and the deformed sections'.
  for (LevelSet& g : swept_grids) ill.grids.push_back(std::move(g));
  for (LevelSet& g : section_grids) ill.grids.push_back(std::move(g));
  ill.layout_camera = scene.camera;
  a.up_from_camera = scene.output.up_from_camera;
  if (scene.output.fit) {
    const double fov = fitted_fov_deg(a);
    logger().info("still framed on what was built: field of view {:.1f} deg (the scene's {:.1f})", fov,
                  a.camera.fov_deg);
    a.camera.fov_deg = fov;
  }
  report.parts = a.parts.size();
  report.vertices = a.vertex_count();
  report.triangles = a.triangle_count();
  report.time("build_s", since(t_start));
  return ill;
}

void add_model_files(OutputSet& out, const Assembly& a, const std::filesystem::path& dir,
                     const std::string& stem, const ModelFormats& formats, const std::string& glb) {
  const std::vector<std::string> textures = texture_file_names(a, stem);
  if (formats.gltf || formats.obj)  // the textures beside the .gltf and the .obj, as they came
    for (std::size_t i = 0; i < textures.size(); ++i) out.add(dir / textures[i], a.textures[i].bytes);
  if (formats.gltf) {
    const GltfFiles g = write_gltf(a, stem + ".bin", textures);
    out.add(dir / (stem + ".gltf"), g.json);
    out.add(dir / (stem + ".bin"), g.bin);
  }
  if (formats.glb) out.add(dir / (stem + ".glb"), glb.empty() ? write_glb(a) : glb);
  if (formats.obj) {
    const ObjFiles o = write_obj(a, stem + ".mtl", textures);
    out.add(dir / (stem + ".obj"), o.obj);
    out.add(dir / (stem + ".mtl"), o.mtl);
  }
}

namespace {

/// The still of the GLB bytes `glb`, with the looks of `ill`'s scene, the outline's width scaled
/// from the scene's image to `width`.
RgbaImage render_glb(const std::string& glb, const std::string& name, const Illustration& ill, int width,
                     int height, int spp, RenderFigures* figures, Progress* progress) {
  const Assembly written = read_gltf_bytes(glb, name);
  StillOptions so;
  so.width = width;
  so.height = height;
  so.spp = spp;
  so.look = ill.output.look;
  so.look.outline_px *= double(width) / std::max(1, ill.assembly.image.width);
  StillStats stats;
  const RgbaImage img = render_still(written, so, &stats, progress);
  if (figures) *figures = {so.width, so.height, so.spp, stats.seconds, stats.rays};
  logger().info("still {}x{} at {} spp: {:.2f} s, {:.1f} Mrays/s", so.width, so.height, so.spp, stats.seconds,
                double(stats.rays) / std::max(stats.seconds, 1e-9) / 1e6);
  return img;
}

}  // namespace

RgbaImage render_illustration(const Illustration& ill, int width, int height, int spp, RenderFigures* stats,
                              Progress* progress) {
  return render_glb(write_glb(ill.assembly), "illustration.glb", ill, width, height, spp, stats, progress);
}

OutputSet illustration_files(const Illustration& ill, const std::filesystem::path& dir,
                             const std::string& base) {
  Report report = ill.report;
  const auto t = Clock::now();
  const OutputParams& o = ill.output;
  ImageSize image = ill.assembly.image;
  if (o.still && o.width > 0) {  // the scene's aspect
    const double height = double(o.width) * image.height / image.width;
    if (!(height <= 16384))
      throw InputError(
          "", "output.still.width (or --width)",
          fmt::format("a still at most 16384 pixels high expected: the image's {}x{} makes a still "
                      "{} wide {:.0f} high",
                      image.width, image.height, o.width, height));
    image = {o.width, std::max(1, int(std::lround(height)))};
  }
  // The still is rendered from these GLB bytes, so they are made whenever either needs them.
  const std::string glb = o.glb || o.still ? write_glb(ill.assembly) : std::string();
  // The model files are encoded on one thread while the still takes the others (encoding is
  // serial, and a fifth of the demo's time); each part into its own set, joined in a fixed order.
  OutputSet models;
  double export_s = 0;
  auto encode = [&] {
    const auto t0 = Clock::now();
    add_model_files(models, ill.assembly, dir, base, {o.gltf, o.glb, o.obj}, glb);
    models.add(dir / "path.svg", path_svg(ill.curve, ill.metrics, ill.layout_camera, ill.assembly.image));
    for (const auto& [stem, mesh] : {std::pair{"deformed_grid", &ill.deformed_grid},
                                     std::pair{"deformed_vertices", &ill.deformed_vertices}}) {
      if (!*mesh) continue;
      Assembly one;
      Part part{stem, **mesh, {}, {}};
      part.material.name = stem;
      part.material.base_color = kStructureColor;
      one.parts.push_back(std::move(part));
      add_model_files(models, one, dir, stem, {false, false, true});
    }
    if (!ill.grids.empty()) {
      std::vector<const LevelSet*> grids;
      for (const LevelSet& g : ill.grids) grids.push_back(&g);
      models.add(dir / (base + ".vdb"), encode_vdb(grids));
    }
    export_s = since(t0);
  };
  std::string png;
  RenderFigures figures;
  if (o.still) {
    tbb::task_group encoding;
    encoding.run(encode);
    try {
      Progress progress("render", std::size_t(image.height));
      const RgbaImage img =
          render_glb(glb, base + ".glb", ill, image.width, image.height, o.spp, &figures, &progress);
      progress.finish();
      png = encode_png(img);
    } catch (...) {
      encoding.wait();
      throw;
    }
    encoding.wait();  // rethrows what the encoding threw
  } else {
    const Activity shown("encode the files");
    encode();
  }
  OutputSet out = std::move(models);
  report.time("export_s", export_s);
  if (o.still) {
    out.add(dir / (base + ".png"), std::move(png));
    report.render = figures;
    report.time("render_s", figures.seconds);
  }
  // The whole: building, then the files' phase as the clock saw it (the encoding and the still
  // overlap).
  double build = 0;
  for (const auto& [step, seconds] : report.timings)
    if (step == "build_s") build += seconds;
  report.time("total_s", build + since(t));
  for (const auto& p : out.paths()) report.files.push_back(p.filename().string());
  report.files.push_back("report.json");
  out.add(dir / "report.json", report_json(report));
  return out;
}

}  // namespace serpentine
