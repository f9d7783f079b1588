// SPDX-License-Identifier: GPL-3.0-or-later
// The pipeline's steps (docs/architecture.md): volume surfaces as parts, sculpting, the structure
// prepared and deformed along its sections, the cross-section image swept along its sections.
#include "serpentine/pipeline/steps.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>

#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/deform/cross_section.h"
#include "serpentine/deform/sweep.h"
#include "serpentine/exporters/mesh_read.h"
#include "serpentine/exporters/png.h"
#include "serpentine/volume/volume_io.h"

namespace serpentine {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

NurbsCurve reversed(const NurbsCurve& c) {
  NurbsCurve r = c;
  std::reverse(r.control_points.begin(), r.control_points.end());
  std::reverse(r.weights.begin(), r.weights.end());
  const double a = c.u_min(), b = c.u_max();
  for (std::size_t i = 0; i < c.knots.size(); ++i) r.knots[i] = a + b - c.knots[c.knots.size() - 1 - i];
  return r;
}

}  // namespace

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

Material label_material(const LabelTable& table, int id, const Material& fallback) {
  Material m = fallback;
  if (auto it = table.find(id); it != table.end()) {
    m.name = it->second.name;
    const auto& c = it->second.color;
    m.base_color = srgb_to_linear(c[0], c[1], c[2]);
    m.base_color.a = fallback.base_color.a;
  }
  return m;
}

Part surface_part(const Surface& surface, const std::string& name, const std::optional<Color>& color,
                  const Color& fallback) {
  Part part;
  part.name = part.material.name = name;
  part.mesh = surface.mesh;
  part.material.base_color = fallback;
  if (surface.label_ids.size() == 1)
    part.material = label_material(surface.table, surface.label_ids.front(), part.material);
  if (color) part.material.base_color = *color;
  return part;
}

SculptResult apply_sculpt(const SculptParams& p, const Camera& camera, const ImageSize& image) {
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
    stroke.tool = s.tool == StrokeTool::peel    ? Tool::peel
                  : s.tool == StrokeTool::laser ? Tool::laser
                                                : Tool::drill;
    stroke.path_px = s.path;
    stroke.polygon_px = s.polygon;
    stroke.centre_px = s.center;
    stroke.radius_px = s.radius_px;
    stroke.depth = s.depth;
    stroke.layer_spacing = s.layer_spacing;
    const std::vector<Vec3> points = tool_points(material, r.grid, camera, image, stroke);
    r.grid.radiate(points);
    r.points += points.size();
  }
  r.removed = r.grid.removed_mask();
  return r;
}

std::pair<Assembly, Assembly> sculpt_before_after(const Scene& scene, const SculptResult& sculpted) {
  std::optional<Part> structure;
  if (scene.structure)
    structure = surface_part(extract_surface(surface_spec(*scene.structure), scene.source, "structure."),
                             "structure", scene.structure->color, kStructureColor);
  std::pair<Assembly, Assembly> out;
  for (const bool after : {false, true}) {
    SurfaceSpec spec = surface_spec(*scene.context);
    if (after) sculpted.cut(spec);
    Assembly& a = after ? out.second : out.first;
    a.camera = scene.camera;
    a.image = scene.image;
    a.parts.push_back(surface_part(extract_surface(spec, scene.source, "context."), "context",
                                   scene.context->color, kContextColor));
    if (structure) a.parts.push_back(*structure);
  }
  return out;
}

std::pair<std::size_t, std::size_t> structure_sections(const std::vector<SectionParams>& sections) {
  std::size_t first = sections.size(), last = 0;
  for (std::size_t i = 0; i < sections.size(); ++i)
    if (sections[i].source == SectionSource::structure) first = std::min(first, i), last = i;
  return {first, last};
}

double focal_cap(double s, double s0, double s1, double scale) {
  const double ramp = s1 - 0.25 * (s1 - s0);
  if (s < ramp || s > s1) return 1.0;
  const double x = (s - ramp) / (s1 - ramp);
  return 1 + (scale - 1) * x * x * (3 - 2 * x);
}

Assembly read_scene_mesh(const std::string& path, double mm_per_unit) {
  Assembly a = read_mesh_asset(path);
  // Into the scene's millimetres: glTF is metres by its specification, the others as the scene says.
  const double mm = is_gltf_file(path) ? 1000.0 : mm_per_unit > 0 ? mm_per_unit : 1.0;
  for (Part& part : a.parts)
    for (Vec3& v : part.mesh.positions) v *= mm;
  a.metres_per_unit = 0.001;
  return a;
}

namespace {

/// Which vertices of a mesh structure's largest component lie on a side branch of its flow
/// skeleton: each vertex by position in the flow's mesh, then by the flow's correspondence the graph
/// node it contracted to, and that node's place off the main path (SkeletonPath::in_branch).
void mark_side_branches(const TriangleMesh& merged, StructureSource& out) {
  out.branch.assign(merged.positions.size(), {-1, 0.0});
  if (!out.found.flow || out.found.path.in_branch.empty()) return;
  const McfResult& flow = *out.found.flow;
  const SkeletonPath& path = out.found.path;
  std::vector<int> node_of(flow.mesh.positions.size(), -1);
  for (std::size_t i = 0; i < flow.graph.correspondence.size(); ++i)
    for (int v : flow.graph.correspondence[i])
      if (v >= 0 && std::size_t(v) < node_of.size()) node_of[std::size_t(v)] = int(i);
  std::map<std::array<double, 3>, int> vertex_at;
  for (std::size_t v = 0; v < flow.mesh.positions.size(); ++v) {
    const Vec3& q = flow.mesh.positions[v];
    vertex_at.emplace(std::array<double, 3>{q.x(), q.y(), q.z()}, int(v));
  }
  for (std::size_t v = 0; v < merged.positions.size(); ++v) {
    if (out.component[v] != 0) continue;
    const Vec3& q = merged.positions[v];
    const auto it = vertex_at.find({q.x(), q.y(), q.z()});
    if (it == vertex_at.end()) continue;
    const int node = node_of[std::size_t(it->second)];
    if (node < 0 || std::size_t(node) >= path.in_branch.size() || !path.in_branch[std::size_t(node)])
      continue;
    out.branch[v] = {path.attachment[std::size_t(node)], path.hang[std::size_t(node)]};
    ++out.branch_vertices;
  }
}

/// Smoother until the skeleton's bends are no tighter than the structure is thick: a point farther
/// from the skeleton than the radius of curvature there has no one nearest skeleton point, and the
/// map folds on the structure's own side, however thin it is laid (a fat femur on a path that
/// wiggles). One reverse-subdivision level more at a time (at most 6), while that helps
/// (docs/deformation.md, "Far places").
void smooth_to_thickness(const TriangleMesh& main, double voxel, int levels, const std::string& scene_file,
                         StructureSkeleton& found) {
  const std::size_t every = std::max<std::size_t>(1, main.positions.size() / 20000);
  auto too_far = [&](const NurbsCurve& c) {
    const SweepCurve curve(c, std::max(0.5 * voxel, 1e-4), Vec3(0, 0, 1), 8 * voxel);
    std::size_t n = 0;
    for (std::size_t v = 0; v < main.positions.size(); v += every) {
      const Vec3 l = curve.local(main.positions[v]);
      const double s = std::clamp(l.x(), 0.0, curve.length());
      n += std::hypot(l.y(), l.z()) >= 0.9 * curve.radius_of_curvature(s);
    }
    return n;
  };
  std::size_t worst = too_far(found.curve);
  const int asked = levels;
  while (worst > 0 && levels < 6) {
    NurbsCurve smoother = smooth_skeleton(found.path.points, found.voxel, levels + 1);
    const std::size_t n = too_far(smoother);
    if (n >= worst) break;
    worst = n, ++levels, found.curve = std::move(smoother);
  }
  if (levels > asked)
    logger().info(
        "{}: structure: skeleton smoothed by {} levels (deform.levels {}): its bends were tighter "
        "than the structure is thick",
        scene_file, levels, asked);
}

}  // namespace

StructureSource prepare_structure(const VolumeSurfaceParams& p, const DeformParams& deform,
                                  const std::string& scene_file, const Vec3& next_node) {
  const auto t0 = Clock::now();
  StructureSource out;
  SkeletonOptions options;
  options.levels = deform.levels;
  options.method = deform.skeleton == SkeletonChoice::thinning ? SkeletonMethod::thinning
                   : deform.skeleton == SkeletonChoice::mcf    ? SkeletonMethod::mcf
                                                               : SkeletonMethod::automatic;
  options.ends = p.ends;
  if (!p.mesh.empty()) {
    out.is_mesh = true;
    Assembly asset = read_scene_mesh(p.mesh, p.mesh_mm_per_unit);
    out.textures = asset.textures;
    for (Part& part : asset.parts) {
      const bool picked = p.node.empty() || part.name == p.node ||
                          std::find(part.path.begin(), part.path.end(), p.node) != part.path.end();
      (picked ? out.parts : out.context).push_back(std::move(part));
    }
    if (out.parts.empty()) {
      std::string names;
      for (const Part& part : out.context) names += (names.empty() ? "" : ", ") + part.path.back();
      throw InputError(scene_file, "structure.node",
                       fmt::format("the name of a node, object or group of {} expected (it has: {})", p.mesh,
                                   names.substr(0, 300)));
    }
    TriangleMesh merged;
    for (const Part& part : out.parts) merged.append(part.mesh);
    std::tie(out.component, out.components) = connected_components(merged);
    out.mesh = merged;
    const auto [lo, hi] = bounds(out.mesh);
    // The comparison's voxel follows the mesh: about four voxels of surface per triangle, between
    // a 128th and a 32nd of the diagonal, so a 12-triangle box is not sampled like a scan.
    const double area = surface_area(out.mesh);
    const double diagonal = (hi - lo).norm();
    out.voxel = p.voxel_size > 0 ? p.voxel_size
                                 : std::clamp(std::sqrt(area / (4.0 * double(out.mesh.triangles.size()))),
                                              diagonal / 128, diagonal / 32);
    if (p.axis) {
      out.skeleton = clamped_bspline({p.axis->first, p.axis->second}, 1);
    } else {
      // The skeleton of the largest component: the others ride along with it.
      std::vector<int> largest;
      for (std::size_t v = 0; v < merged.positions.size(); ++v)
        if (out.component[v] == 0) largest.push_back(int(v));
      const TriangleMesh main = welded(merged.subset(largest));
      if (out.components > 1)
        logger().warn(
            "{}: structure: {} has {} connected components; the skeleton is the largest's ({} of {} "
            "triangles), the others are carried along rigidly",
            scene_file, p.mesh, out.components, main.triangles.size(), merged.triangles.size());
      options.method = SkeletonMethod::mcf;  // a mesh has no mask to thin
      out.found = structure_skeleton(main, nullptr, out.voxel, p.mesh, options);
      smooth_to_thickness(main, out.voxel, options.levels, scene_file, out.found);
      out.skeleton = out.found.curve;
      mark_side_branches(merged, out);
      if (out.branch_vertices > 0)
        logger().warn(
            "{}: structure: {} side branch{} of {} ({} vertices) ride along rigidly with the frame "
            "where they leave the main path",
            scene_file, out.found.path.branches, out.found.path.branches == 1 ? "" : "es", p.mesh,
            out.branch_vertices);
    }
    if (deform.compare) out.level_set = level_set_from_mesh(welded(out.mesh), out.voxel, p.mesh);
  } else {
    SurfaceSpec spec = surface_spec(p);
    spec.keep_mask = true;
    Surface s = extract_surface(spec, scene_file, "structure.");
    out.mesh = std::move(s.mesh);
    out.level_set = std::move(s.level_set);
    out.voxel = out.level_set.voxel_size();
    out.label_ids = s.label_ids;
    out.table = s.table;
    const bool thinning = options.method != SkeletonMethod::mcf;
    out.found = structure_skeleton(out.mesh, thinning ? &*s.mask : nullptr,
                                   s.mask->geometry.spacing.minCoeff(), scene_file, options);
    out.skeleton = out.found.curve;
  }
  for (const std::string& w : out.found.warnings) logger().warn("{}: structure: {}", scene_file, w);
  // Start from the end whose tangent heads more toward the curve's second node (the curve then
  // turns least where it leaves the structure's place), or the other when asked.
  const auto da = out.skeleton.derivatives(out.skeleton.u_min(), 1);
  const auto db = out.skeleton.derivatives(out.skeleton.u_max(), 1);
  const double score_a = da[1].normalized().dot((next_node - da[0]).normalized());
  const double score_b = (-db[1]).normalized().dot((next_node - db[0]).normalized());
  const bool flip = (score_b > score_a) != deform.reverse;
  if (flip) out.skeleton = reversed(out.skeleton);
  out.seconds = since(t0);
  return out;
}

namespace {

/// How thick the structure is about its skeleton: the 90th percentile of its surface's distance
/// from it (of at most 20,000 vertices, against 256 points of the skeleton).
double structure_thickness(const StructureSource& source) {
  const std::vector<Vec3>& v = source.mesh.positions;
  if (v.empty()) return 0;
  std::vector<Vec3> axis;
  const ArcLength arc(source.skeleton);
  for (double u : arc.uniform_params(256)) axis.push_back(source.skeleton.point(u));
  const std::size_t step = std::max<std::size_t>(1, v.size() / 20000);
  std::vector<double> d;
  for (std::size_t i = 0; i < v.size(); i += step) {
    double best = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j + 1 < axis.size(); ++j) {
      const Vec3 e = axis[j + 1] - axis[j];
      const double t = std::clamp((v[i] - axis[j]).dot(e) / std::max(e.squaredNorm(), 1e-300), 0.0, 1.0);
      best = std::min(best, (v[i] - (axis[j] + t * e)).squaredNorm());
    }
    d.push_back(std::sqrt(best));
  }
  auto at = d.begin() + std::ptrdiff_t(0.9 * double(d.size() - 1));
  std::nth_element(d.begin(), at, d.end());
  return *at;
}

}  // namespace

CurveParams attached_curve(const CurveParams& curve, const std::vector<SectionParams>& sections,
                           const DeformParams& deform, const StructureSource& source) {
  CurveParams c = curve;
  // The structure's caps are as thick as it is: the turns toward the eye must not fold them.
  const double thickness = structure_thickness(source);
  c.cap_radius.resize(sections.size(), 0.0);
  c.section_radius.resize(sections.size(), 0.0);
  for (std::size_t k = 0; k < sections.size(); ++k)
    if (sections[k].source == SectionSource::structure) {
      c.section_radius[k] = std::max(c.section_radius[k], thickness);
      c.cap_radius[k] = std::max(c.cap_radius[k], thickness * sections[k].cap.scale);
    }
  if (!deform.attach || structure_sections(sections).first != 0) return c;
  const auto d = source.skeleton.derivatives(source.skeleton.u_min(), 1);
  c.start_point = d[0];
  c.start_tangent = d[1].normalized();
  return c;
}

namespace {

/// The smallest radius of curvature of `tgt` over [a, b].
double min_radius_of_curvature(const SweepCurve& tgt, double a, double b) {
  double r = std::numeric_limits<double>::infinity();
  const int n = 400;
  for (int i = 0; i <= n; ++i) r = std::min(r, tgt.radius_of_curvature(a + (b - a) * i / n));
  return r;
}

/// A mesh structure's parts as they are laid: cut along the skeleton, merged, with each vertex's rigid
/// anchor.
struct LaidMesh {
  TriangleMesh mesh;
  std::vector<Anchor> rigid;
};

/// A mesh structure's parts laid along the curve (deform_structure's mesh branch): cut along the skeleton
/// so the bend shows, the other components carried rigidly, the fit checked on the result and, with
/// deform.fit "shrink", the thickness lowered until nothing flips or cuts through itself.
LaidMesh deform_mesh_parts(const StructureSource& source, const SweepMap& shown, const SweepOptions& capped,
                           const SweepCurve& src, const SweepCurve& tgt, const VolumeSurfaceParams& p,
                           const DeformParams& deform, const std::string& scene_file,
                           const Material& fallback, double k0, DeformedStructure& out) {
  DeformationFigures::MeshFigures m;
  m.components = source.components;
  m.branch_vertices = source.branch_vertices;
  m.fit = deform.fit == OverlapPolicy::fail ? "fail" : deform.fit == OverlapPolicy::warn ? "warn" : "shrink";
  m.compared = deform.compare;
  // Each component other than the skeleton's rides with the frame nearest its centre; each side
  // branch with the frame where it leaves the main path, blended into the sweep over its first
  // spur length (docs/deformation.md, "Side branches").
  std::vector<std::vector<Anchor>> anchors(source.parts.size());
  {
    std::map<int, std::pair<Vec3, int>> centres;
    std::size_t offset = 0;
    for (const Part& part : source.parts)
      for (const Vec3& v : part.mesh.positions) {
        auto& c = centres.try_emplace(source.component[offset++], Vec3::Zero(), 0).first->second;
        c.first += v, ++c.second;
      }
    std::map<int, double> at;
    for (const auto& [c, sum] : centres)
      if (c != 0) at[c] = std::clamp(src.local(sum.first / sum.second).x(), 0.0, src.length());
    std::map<int, double> attached;  // a branch's attachment node -> its source arc length
    const double blend = std::max(source.found.spur_length, 1e-9);
    offset = 0;
    for (std::size_t i = 0; i < source.parts.size(); ++i) {
      m.triangles_in += source.parts[i].mesh.triangles.size();
      for (std::size_t v = 0; v < source.parts[i].mesh.positions.size(); ++v, ++offset) {
        Anchor a;
        const int c = source.component[offset];
        const auto [node, hang] =
            offset < source.branch.size() ? source.branch[offset] : std::make_pair(-1, 0.0);
        if (c != 0) {
          a.s = at[c];
        } else if (node >= 0) {
          auto it = attached.find(node);
          if (it == attached.end()) {
            const Vec3& q = source.found.flow->graph.nodes[std::size_t(node)];
            it = attached.emplace(node, std::clamp(src.local(q).x(), 0.0, src.length())).first;
          }
          const double t = std::clamp(hang / blend, 0.0, 1.0);
          a.s = it->second;
          a.weight = t * t * (3 - 2 * t);
        }
        anchors[i].push_back(a);
      }
    }
  }
  // Edges no longer along the skeleton than a fifth of the tightest bend's radius (about 11 degrees
  // of arc each), in the source's units (the structure is stretched along the curve), and finer by
  // sqrt(k) when the fit thins it by k: a chord's sagitta grows with its length squared, and must
  // stay small against the thinned walls.
  const double bend = min_radius_of_curvature(tgt, shown.target_s0(), shown.target_s1());
  const double max_edge = std::isfinite(bend) ? 0.2 * bend / std::max(1.0, shown.stretch()) : 0;
  struct Round {
    double k = 1, max_edge = 0;
    std::vector<Part> parts;  ///< cut, deformed
    LaidMesh laid;            ///< cut, as they came
    FoldCheck folds;
    std::size_t score = 0;  ///< folding triangles plus new self-intersections
    std::size_t fresh = 0;  ///< new self-intersections
    bool complete = true;
    TriangleMesh after;  ///< the parts deformed, merged
    bool counted = false;
    std::size_t far = 0;  ///< vertices carried rigidly because the map folded there
  };
  // CGAL's test on a cut mesh of long thin triangles grows past linear (their boxes overlap), so
  // it runs up to a size; past it the map's own fold test stands alone and the report says so.
  constexpr std::size_t kIntersectionBudget = 400000;
  auto count_intersections = [&](Round& r) {
    r.counted = true;
    if (r.after.triangles.size() > kIntersectionBudget) {
      m.intersections_counted = false;
      return;
    }
    m.intersections_counted = true;
    r.folds.self_intersections_before = self_intersections(r.laid.mesh);
    r.folds.self_intersections_after = self_intersections(r.after);
    // Self-intersections of the input (a CAD mesh's coincident faces) come and go by rounding:
    // only more than 5% (and 2) new ones count.
    const double fresh =
        double(r.folds.self_intersections_after) - (1.05 * double(r.folds.self_intersections_before) + 2);
    r.fresh = fresh > 0 ? std::size_t(fresh) : 0;
  };
  auto lay = [&](double k) {
    Round r;
    r.k = k;
    r.max_edge = max_edge * std::sqrt(std::min(k, 1.0));
    SweepOptions o = capped;
    o.scale = capped.scale * k;
    const SweepMap map(src, tgt, o);
    TriangleMesh after;
    for (std::size_t i = 0; i < source.parts.size(); ++i) {
      Part part = source.parts[i];
      std::vector<Anchor> anchor = anchors[i];
      // Where the map folds or tears on the mesh as it came (a place farther from the skeleton
      // than its bend allows, or about as near to two stretches of it), the place rides rigidly
      // with the frame around it, and is not cut: cut, a tear would be drawn out into a sheet.
      r.far += carry_folds_rigidly(part.mesh, map, anchor);
      if (r.max_edge > 0) {
        // Each vertex's arc length as it is carried: a rigid place's is its anchor's.
        std::vector<double> along(part.mesh.positions.size());
        for (std::size_t v = 0; v < along.size(); ++v)
          along[v] = anchor[v].arc(src.local(part.mesh.positions[v]).x());
        // Only what must bend is cut: along the skeleton, at levels of its arc length. Up to 64
        // times the triangles it came with (at least 1M); past that, coarser, with a warning.
        const std::size_t cap = std::max<std::size_t>(64 * part.mesh.triangles.size(), 1000000);
        std::vector<Slice> made;
        r.complete = slice_along(part.mesh, along, r.max_edge, cap, &made) && r.complete;
        // A new vertex is carried as its edge's ends are, weighed by where it lies (a swept end
        // weighs 0).
        for (const Slice& c : made) {
          const Anchor x = anchor[std::size_t(c.a)], y = anchor[std::size_t(c.b)];
          Anchor mid;
          if (!x.swept() || !y.swept()) {
            mid.s = !x.swept() && (y.swept() || x.weight >= y.weight) ? x.s : y.s;
            mid.weight = (1 - c.t) * (x.swept() ? 0 : x.weight) + c.t * (y.swept() ? 0 : y.weight);
          }
          anchor.push_back(mid);
        }
      }
      // And where the cut mesh shows more.
      if (part.mesh.positions.size() > anchors[i].size())
        r.far += carry_folds_rigidly(part.mesh, map, anchor);
      r.laid.mesh.append(part.mesh);
      r.laid.rigid.insert(r.laid.rigid.end(), anchor.begin(), anchor.end());
      part.mesh = deform_vertices(std::move(part.mesh), map, anchor);
      after.append(part.mesh);
      r.parts.push_back(std::move(part));
    }
    // Where the map folds, counted first (nowhere when no place had to be carried rigidly: that
    // test found no fold); CGAL's self-intersection test (the costly one) only when it does not,
    // or for the report of the round kept.
    r.folds.flipped = r.far > 0 ? folding_triangles(r.laid.mesh, map, r.laid.rigid) : 0;
    r.after = std::move(after);
    if (r.folds.flipped == 0) count_intersections(r);
    r.score = r.folds.flipped + r.fresh;
    return r;
  };
  // Deform and check; with deform.fit "shrink", start from the thickness the curve's clearance allows
  // (k0), thin it by 0.75 at a time while that helps, and keep the best round.
  double k = deform.fit == OverlapPolicy::shrink ? k0 : 1.0;
  Round best = lay(k);
  m.fit_rounds = 1;
  for (int worse = 0;
       best.score > 0 && deform.fit == OverlapPolicy::shrink && m.fit_rounds < 12 && worse < 2;) {
    k *= 0.75;
    Round next = lay(k);
    ++m.fit_rounds;
    if (next.score < best.score) {
      worse = 0;
      best = std::move(next);
    } else {
      ++worse;  // thinner did not help: one more try, then the best so far
    }
  }
  if (!best.counted) count_intersections(best), best.score = best.folds.flipped + best.fresh;
  m.max_edge = best.max_edge;
  m.far_vertices = best.far;
  m.scale = p.scale * best.k;
  m.folds = best.folds;
  for (const Part& part : best.parts) m.triangles_out += part.mesh.triangles.size();
  for (const Anchor& a : best.laid.rigid) m.rigid_vertices += a.rigid();
  if (!m.intersections_counted)
    logger().warn(
        "{}: structure: {} triangles: too many for the self-intersection test (at most {}); only "
        "the map's folds were checked",
        scene_file, best.after.triangles.size(), kIntersectionBudget);
  if (best.far > 0)
    logger().warn(
        "{}: structure: {} vertices lie farther from the skeleton than its bends allow, or about as near "
        "to two stretches of it; those places ride rigidly with the frame around them instead of folding "
        "or tearing",
        scene_file, best.far);
  if (!best.complete)
    logger().warn(
        "{}: structure: too many triangles to cut finely enough for the bend (slices {:.3g} apart along the "
        "skeleton wanted); it may look faceted",
        scene_file, best.max_edge);
  const std::string what =
      m.intersections_counted
          ? fmt::format(
                "{} triangles where the map folds and {} self-intersecting triangle pairs (the mesh "
                "as it came has {})",
                m.folds.flipped, m.folds.self_intersections_after, m.folds.self_intersections_before)
          : fmt::format("{} triangles where the map folds (self-intersections not counted)", m.folds.flipped);
  if (best.score > 0 && deform.fit == OverlapPolicy::fail)
    throw InputError(scene_file, "deform.fit",
                     fmt::format("laid along the curve, the structure folds: {}; a thinner structure "
                                 "(structure.scale), a gentler curve, or deform.fit \"shrink\" expected",
                                 what));
  if (best.score > 0)
    logger().warn("{}: structure: folds once laid along the curve: {}{}", scene_file, what,
                  deform.fit == OverlapPolicy::shrink
                      ? fmt::format(" (the best of {} thicknesses tried: {:.2f})", m.fit_rounds, m.scale)
                      : "");
  else if (best.k < 1)
    logger().warn(
        "{}: structure: shrunk to {:.2f} of its thickness so that it does not fold (deform.fit "
        "\"shrink\"; structure.scale sets it)",
        scene_file, m.scale);
  for (Part& part : best.parts) {
    // The structure keeps its own materials; a colour or opacity the scene gives wins.
    if (part.material.name.empty()) part.material = fallback;
    if (p.color) part.material.base_color = *p.color;
    if (p.opacity < 1) part.material.base_color.a *= p.opacity;
    m.parts.push_back(part.name);
    out.parts.push_back(std::move(part));
  }
  out.report.mesh = std::move(m);
  return std::move(best.laid);
}

}  // namespace

DeformedStructure deform_structure(const StructureSource& source, const SnakingCurve& curve,
                                   const std::vector<SectionParams>& scene_sections,
                                   const VolumeSurfaceParams& p, const DeformParams& deform,
                                   const std::string& scene_file) {
  const auto t0 = Clock::now();
  const auto [first, last] = structure_sections(scene_sections);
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
  base.preserve_volume = deform.preserve_volume;
  base.roll_deg = deform.roll_deg;
  base.scale = p.scale;
  const SweepMap whole(src, tgt, base);
  const RadialProfile radius = radial_profile(whole, source.mesh.positions, source.voxel);

  // Focal caps: each structure section widens to its cap scale over its last quarter.
  std::vector<std::array<double, 3>> caps;  // s0, s1, scale
  for (std::size_t k = first; k <= last; ++k)
    caps.push_back(
        {curve.sections[k].start * length, curve.sections[k].end * length, scene_sections[k].cap.scale});
  SweepOptions capped = base;
  capped.profile = [caps](double st) {
    double scale = 1;
    for (const auto& [a, b, c] : caps) scale = std::max(scale, focal_cap(st, a, b, c));
    return scale;
  };
  const SweepMap shown(src, tgt, capped);
  DeformedStructure out;
  DeformationFigures& r = out.report;
  r.fold_over = find_fold_overs(shown, [&](double s) { return radius.at(s); });
  // A mesh structure the fit shrinks is told about once, by the fit, at the thickness it chose.
  const bool fit_by_shrinking = source.is_mesh && deform.fit == OverlapPolicy::shrink;
  for (const FoldOver& f : r.fold_over)
    logger().log(fit_by_shrinking ? spdlog::level::info : spdlog::level::warn,
                 "{}: structure: {} ({}) at arc length {:.1f}: {}", scene_file,
                 fit_by_shrinking ? "would fold over" : "folds over", fold_kind_name(f.kind), f.s, f.remedy);

  // The sections.
  Material material;
  material.name = "structure";
  material.base_color = kStructureColor;
  if (source.label_ids.size() == 1)
    material = label_material(source.table, source.label_ids.front(), material);
  if (p.color) material.base_color = *p.color;
  material.base_color.a = p.opacity;
  LaidMesh laid;
  if (source.is_mesh) {
    // The fold-over check on the curve (radius against the bends and the rows) gives where the fit
    // starts: thin enough that no place folds, with 5% to spare, as the tubes shrink.
    double k0 = 1;
    for (const FoldOver& f : r.fold_over) k0 = std::min(k0, 0.95 / std::max(f.ratio, 1e-9));
    laid = deform_mesh_parts(source, shown, capped, src, tgt, p, deform, scene_file, material, k0, out);
    r.mesh_sections = std::make_pair(first, last);
  }

  // The whole structure both ways, without caps, for the agreement (a mesh structure: unless
  // deform.compare is off).
  // A mesh structure is compared at the thickness its fit chose.
  SweepOptions fitted = base;
  if (out.report.mesh) fitted.scale = out.report.mesh->scale;
  const SweepMap compared =
      out.report.mesh && fitted.scale != base.scale ? SweepMap(src, tgt, fitted) : whole;
  SurfaceDistance agree;
  auto t = Clock::now();
  if (!source.is_mesh || deform.compare) {
    LevelSet whole_grid = deform_level_set(source.level_set, compared,
                                           grid_options_for(compared, radius, source.voxel), &r.whole_grid);
    out.grid_mesh = mesh_level_set(whole_grid);
    r.grid_seconds = since(t);
    t = Clock::now();
    // A mesh structure's vertices as they are laid: split to bend, other components rigid.
    out.vertex_mesh = source.is_mesh ? deform_vertices(laid.mesh, compared, laid.rigid)
                                     : deform_vertices(source.mesh, compared);
    r.vertex_seconds = since(t);
    agree = compare_surfaces(whole_grid, out.grid_mesh, out.vertex_mesh, source.voxel);
    logger().info(
        "structure deformed: stretch {:.2f}, grid and vertices agree within {:.2f} voxels ({:.2f} mean)",
        compared.stretch(), agree.hausdorff / source.voxel, agree.mean / source.voxel);
    if (agree.hausdorff > 2 * source.voxel)
      logger().warn(
          "{}: structure: the grid and the vertex deformation differ by {:.1f} voxels (more than 2): "
          "the structure is not well represented by its skeleton (look for folds and far parts)",
          scene_file, agree.hausdorff / source.voxel);
    if (source.is_mesh) {
      out.grids.push_back(std::move(whole_grid));
      out.grids.back().set_name("structure_deformed");
    }
  } else {
    out.vertex_mesh = deform_vertices(source.mesh, compared);
    r.vertex_seconds = since(t);
  }

  if (!source.is_mesh) {
    // The layers: the structure as one, or (deform.strip_labels) each of its labels, outermost
    // first, section j showing them from its j-th (or its strip) inward.
    struct Layer {
      std::string name;
      std::vector<std::string> labels;
      Material material;
    };
    std::vector<Layer> layers;
    if (deform.strip_labels) {
      for (std::size_t i = 0; i < p.labels.size(); ++i) {
        Material m = material;
        m.name = p.labels[i];
        m = label_material(source.table, source.label_ids[i], m);
        layers.push_back({m.name, {p.labels[i]}, m});
      }
    } else {
      layers.push_back({"structure", p.labels, material});
    }
    std::map<std::pair<int, std::size_t>, LevelSet> cache;  // (level, layer)
    auto layer_grid = [&](int level, std::size_t i) -> const LevelSet& {
      if (!deform.strip_labels && level == p.level) return source.level_set;
      auto it = cache.find({level, i});
      if (it == cache.end()) {
        SurfaceSpec spec = surface_spec(p);
        spec.level = level;
        spec.labels = layers[i].labels;
        it =
            cache.emplace(std::make_pair(level, i), extract_surface(spec, scene_file, "structure.").level_set)
                .first;
      }
      return it->second;
    };
    for (std::size_t k = first; k <= last; ++k) {
      const int level = scene_sections[k].level.value_or(p.level + int(last - k));
      const std::size_t strip =
          deform.strip_labels
              ? std::size_t(scene_sections[k].strip.value_or(int(std::min(k - first, layers.size() - 1))))
              : 0;
      if (strip >= layers.size())
        throw InputError(scene_file, fmt::format("sections[{}].strip", k),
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
        o.covers_band = false;  // two voxels past the cut: the band is dilated from the crossings
        o.clip = std::make_pair(k > first ? a : -std::numeric_limits<double>::infinity(), b);
        DeformedSectionFigures f;
        LevelSet deformed = deform_level_set(grid, shown, o, &f.grid);
        deformed.set_name(fmt::format("section_{}_{}", k + 1, layers[i].name));
        Part part{fmt::format("section_{}/{}", k + 1, layers[i].name),
                  mesh_level_set(deformed),
                  layers[i].material,
                  {}};
        f.section = k;
        f.layer = layers[i].name;
        f.level = level;
        f.voxel_size = h;
        f.s0 = a;
        f.s1 = b;
        f.cap_scale = scene_sections[k].cap.scale;
        f.seconds = since(t);
        f.triangles = part.mesh.triangles.size();
        f.watertight = inspect_topology(part.mesh, 1e-6).watertight();
        r.sections.push_back(f);
        logger().info("section {}: {} at level {} ({} voxels sampled, {} triangles)", k + 1, layers[i].name,
                      level, f.grid.voxels, part.mesh.triangles.size());
        out.parts.push_back(std::move(part));
        out.grids.push_back(std::move(deformed));
      }
    }
  }

  const Frame start = tgt.at(s0);
  r.hausdorff_voxels = agree.hausdorff / source.voxel;
  r.mean_voxels = agree.mean / source.voxel;
  r.voxel = source.voxel;
  r.source = source.is_mesh ? p.mesh : p.volume;
  r.skeleton_used = source.is_mesh && p.axis ? "axis" : skeleton_method_name(source.found.used);
  r.skeleton_length = src.length();
  r.branches = source.found.path.branches;
  r.loops = source.found.path.loops;
  r.skeleton_start = src.frames().front().origin;
  r.skeleton_end = src.frames().back().origin;
  r.target_s0 = s0;
  r.target_s1 = s1;
  r.target_start = start.origin;
  r.target_tangent = start.tangent;
  r.attached = deform.attach && first == 0;
  r.stretch = whole.stretch();
  r.cross_scale = whole.cross_scale();
  r.preserve_volume = deform.preserve_volume;
  r.roll_deg = deform.roll_deg;
  r.volume_ratio = signed_volume(out.vertex_mesh) / signed_volume(source.mesh);
  r.radius_max = radius.r_max;
  r.vertex_count = source.mesh.positions.size();
  r.prepare_seconds = source.seconds;
  r.seconds = since(t0);
  return out;
}

SweptSections sweep_image_sections(const CrossSectionParams& p, const std::vector<LayerParams>& scene_layers,
                                   const std::vector<SectionParams>& scene_sections,
                                   const SnakingCurve& curve, const std::string& scene_file) {
  const auto t0 = Clock::now();
  const CrossSection image =
      cross_section_from_image(decode_png(read_file(p.image), p.image), p.pixel_size, p.image);
  const std::size_t n = image.layers.size();
  if (!scene_layers.empty() && scene_layers.size() != n)
    throw InputError(scene_file, "layers",
                     fmt::format("as many layers as {} has colours ({}, outermost first) expected, got {}",
                                 p.image, n, scene_layers.size()));
  const double length = ArcLength(curve.nurbs).total();
  const double h = p.voxel_size > 0 ? p.voxel_size : p.pixel_size;
  const SweepCurve target(curve.nurbs, std::max(0.5 * h, length / 20000), Vec3(0, 0, 1), 8 * h);
  // The roll grows over the image sections; each section widens to its cap over its last quarter.
  double r0 = length, r1 = 0;
  for (std::size_t k = 0; k < scene_sections.size(); ++k)
    if (scene_sections[k].source == SectionSource::image)
      r0 = std::min(r0, curve.sections[k].start * length), r1 = std::max(r1, curve.sections[k].end * length);
  const double roll = deg_to_rad(p.roll_deg);
  auto roll_at = [=](double s) { return roll * (s - r0) / std::max(r1 - r0, 1e-12); };
  SweptSections out;
  CrossSectionFigures& r = out.report;
  for (std::size_t i = 0; i < n; ++i)
    r.layers.push_back({scene_layers.empty() ? fmt::format("layer_{}", i + 1) : scene_layers[i].name,
                        image.layers[i].hex, image.layers[i].pixels, image.layers[i].outer_radius});
  int j = 0;
  for (std::size_t k = 0; k < scene_sections.size(); ++k) {
    const SectionParams& sp = scene_sections[k];
    if (sp.source != SectionSource::image) continue;
    const std::size_t strip = std::size_t(sp.strip.value_or(std::min(j++, int(n) - 1)));
    if (strip >= n)
      throw InputError(scene_file, fmt::format("sections[{}].strip", k),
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
      const std::string& name = r.layers[i].name;
      grid.set_name(fmt::format("section_{}_{}", k + 1, name));
      Part part;
      part.name = fmt::format("section_{}/{}", k + 1, name);
      if (scene_layers.empty()) {
        part.material.name = name;
        part.material.base_color = image.layers[i].color;
      } else {
        part.material = scene_layers[i].material;
      }
      part.mesh = mesh_level_set(grid, p.adaptivity);
      r.parts.push_back({k, name, stats.voxels, part.mesh.triangles.size(),
                         inspect_topology(part.mesh, 1e-6).watertight()});
      out.parts.push_back(std::move(part));
      out.grids.push_back(std::move(grid));
    }
  }
  r.image = p.image;
  r.width = image.width;
  r.height = image.height;
  r.pixel_size = p.pixel_size;
  r.voxel_size = h;
  r.roll_deg = p.roll_deg;
  r.seconds = since(t0);
  logger().info("cross-section {}: {} layers swept into {} parts", p.image, n, out.parts.size());
  return out;
}

}  // namespace serpentine
