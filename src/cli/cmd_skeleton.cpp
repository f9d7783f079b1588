// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine skeleton: the skeleton stage alone, on a volume or a mesh.
#include <fmt/format.h>

#include <Eigen/Geometry>
#include <chrono>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "pipeline.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/exporters/png.h"
#include "serpentine/render/still.h"
#include "serpentine/skeleton/skeleton.h"
#include "serpentine/volume/surface.h"

namespace serpentine::cli {
namespace {

struct SkeletonOptionsCli {
  std::string input, out, labels, label_file, label_table, use;
  double max_disagreement = 2.0, time_limit = 120;
  int levels = 3, spp = 16;
  McfParams mcf;  ///< 0: CGAL's default
  bool not_medial = false;
};

// Skeleton edges as thin hexagonal prisms, closed, so they show in the still and in any viewer.
TriangleMesh edge_tubes(const SkeletonGraph& g, double radius) {
  TriangleMesh m;
  constexpr int sides = 6;
  for (const auto& [a, b] : g.edges) {
    const Vec3 p = g.nodes[std::size_t(a)], q = g.nodes[std::size_t(b)];
    const Vec3 axis = q - p;
    if (axis.norm() < 1e-12) continue;
    const Vec3 u = orthogonal_to(axis.normalized(), Vec3(0, 0, 1)), v = axis.normalized().cross(u);
    const int base = int(m.positions.size());
    for (const Vec3& end : {p, q})
      for (int s = 0; s < sides; ++s) {
        const double t = 2 * kPi * s / sides;
        m.positions.push_back(end + radius * (std::cos(t) * u + std::sin(t) * v));
      }
    for (int s = 0; s < sides; ++s) {
      const int s1 = (s + 1) % sides;
      m.triangles.push_back({base + s, base + s1, base + sides + s1});
      m.triangles.push_back({base + s, base + sides + s1, base + sides + s});
    }
    for (int s = 1; s + 1 < sides; ++s) {  // end caps
      m.triangles.push_back({base, base + s + 1, base + s});
      m.triangles.push_back({base + sides, base + sides + s, base + sides + s + 1});
    }
  }
  return m;
}

SkeletonGraph polyline_graph(const std::vector<Vec3>& points) {
  SkeletonGraph g;
  g.nodes = points;
  for (std::size_t i = 1; i < points.size(); ++i) g.edges.emplace_back(int(i - 1), int(i));
  return g;
}

nlohmann::json vec3(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

void run_skeleton_command(const SkeletonOptionsCli& o) {
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  const bool mesh_input = is_mesh_file(o.input);
  if (!o.use.empty() && o.use != "mcf" && o.use != "thinning")
    throw InputError("command line", "--use", "mcf or thinning expected, got '" + o.use + "'");
  if (mesh_input && o.use == "thinning")
    throw InputError("command line", "--use", "mcf expected for a mesh (thinning needs a volume)");
  TriangleMesh mesh;
  std::optional<Volume> mask;
  double voxel = 0;  // the unit of the agreement figures
  if (mesh_input) {
    if (!o.labels.empty()) throw InputError("command line", "--labels", "no labels for a mesh input");
    mesh = read_mesh_file(o.input);
  } else {
    if (o.labels.empty())
      throw InputError("command line", "--labels", "the structure's labels expected for a volume");
    SurfaceSpec spec;
    spec.volume = o.input;
    if (!o.label_file.empty()) spec.label_file = o.label_file;
    if (!o.label_table.empty()) spec.label_table = o.label_table;
    spec.labels = split_list(o.labels);
    spec.keep_mask = true;
    Surface s = extract_surface(spec, "command line", "--");
    mesh = std::move(s.mesh);
    mask = std::move(s.mask);
    voxel = mask->geometry.spacing.minCoeff();
  }
  logger().info("{}: {} vertices, {} triangles", o.input, mesh.positions.size(), mesh.triangles.size());

  McfParams params = o.mcf;
  params.time_limit_s = o.time_limit;
  if (o.not_medial) params.medially_centered = false;
  for (const auto& [value, name] : {std::pair{params.max_triangle_angle_deg, "--mcf-max-angle"},
                                    {params.min_edge_length, "--mcf-min-edge"},
                                    {params.area_variation_factor, "--mcf-area-factor"},
                                    {params.quality_speed_tradeoff, "--mcf-quality"},
                                    {params.medially_centered_speed_tradeoff, "--mcf-medial-speed"}})
    if (!(value >= 0)) throw InputError("command line", name, "a number >= 0 expected (0: CGAL's default)");
  if (params.max_iterations < 0)
    throw InputError("command line", "--mcf-iterations", "an integer >= 0 expected");
  const McfResult mcf = mcf_skeleton(mesh, params, o.input);
  for (const auto& w : mcf.repair.warnings) logger().warn("{}: {}", o.input, w);
  logger().info("mean curvature flow: {} iterations, {} nodes", mcf.iterations, mcf.graph.nodes.size());
  if (!mcf.converged)
    logger().warn("{}: the flow stopped at its {} iterations before converging (raise --mcf-iterations)",
                  o.input, mcf.iterations);
  if (voxel == 0) {  // a mesh: its mean edge stands in for the voxel
    double sum = 0;
    for (const auto& t : mcf.mesh.triangles)
      sum += (mcf.mesh.positions[std::size_t(t[0])] - mcf.mesh.positions[std::size_t(t[1])]).norm();
    voxel = sum / double(mcf.mesh.triangles.size());
  }
  // Spurs: shorter than twice the structure's typical radius (the median inscribed radius along the
  // flow skeleton's longest path), and never shorter than three voxels.
  auto spur_length = [&](const SkeletonGraph& g) {
    const std::vector<Vec3> longest = main_path(g, 0).points;
    std::vector<double> radii;
    for (const Vec3& p : resample_polyline(longest, 15)) radii.push_back(surface_distance(mcf.mesh, p));
    std::nth_element(radii.begin(), radii.begin() + long(radii.size() / 2), radii.end());
    return std::max(3 * voxel, 2 * radii[radii.size() / 2]);
  };
  const double spur = spur_length(mcf.graph);
  SkeletonPath flow = main_path(mcf.graph, spur);
  extend_path_ends(flow.points, mcf.mesh);

  std::optional<SkeletonGraph> thinned;
  std::optional<SkeletonPath> thin;
  if (mask) {
    thinned = thin_mask(*mask);
    logger().info("thinning: {} voxels", thinned->nodes.size());
    thin = main_path(*thinned, spur);
    extend_path_ends(thin->points, mcf.mesh);
  }
  const std::string used = !o.use.empty() ? o.use : thin ? "thinning" : "mcf";
  const SkeletonPath& path = used == "thinning" ? *thin : flow;
  if (path.points.size() < 2)
    throw InputError(o.input, "skeleton", "a skeleton longer than one point expected");
  const NurbsCurve curve = smooth_skeleton(path.points, voxel, o.levels);

  nlohmann::json report;
  report["input"] = o.input;
  report["used"] = used;
  report["branches"] = path.branches;
  report["loops"] = path.loops;
  report["components"] = path.components;
  report["spur_length"] = spur;
  report["voxel"] = voxel;
  report["agreement"] = nullptr;
  if (thin) {
    const CurveDistance d = compare_polylines(flow.points, thin->points, 0.25 * voxel);
    report["agreement"] = {{"hausdorff_voxels", d.hausdorff / voxel}, {"mean_voxels", d.mean / voxel}};
    if (d.hausdorff / voxel > o.max_disagreement)
      logger().warn("{}: the two skeletons disagree by {:.1f} voxels (Hausdorff; more than {}); using {}",
                    o.input, d.hausdorff / voxel, o.max_disagreement, used);
  }
  if (path.branches > 0)
    logger().warn("{}: the structure is branched ({} side branches); the main path is used", o.input,
                  path.branches);
  if (path.loops > 0)
    logger().warn("{}: the skeleton has {} loops; cut where the tree leaves them", o.input, path.loops);
  report["mcf"] = {{"iterations", mcf.iterations},
                   {"converged", mcf.converged},
                   {"nodes", mcf.graph.nodes.size()},
                   {"max_triangle_angle_deg", mcf.used.max_triangle_angle_deg},
                   {"min_edge_length", mcf.used.min_edge_length},
                   {"max_iterations", mcf.used.max_iterations},
                   {"area_variation_factor", mcf.used.area_variation_factor},
                   {"quality_speed_tradeoff", mcf.used.quality_speed_tradeoff},
                   {"medially_centered", mcf.used.medially_centered.value_or(true)},
                   {"medially_centered_speed_tradeoff", mcf.used.medially_centered_speed_tradeoff},
                   {"repair",
                    {{"merged_vertices", mcf.repair.merged_vertices},
                     {"removed_faces", mcf.repair.removed_faces},
                     {"filled_holes", mcf.repair.filled_holes},
                     {"dropped_components", mcf.repair.dropped_components},
                     {"warnings", mcf.repair.warnings}}}};
  if (thinned)
    report["thinning"] = {
        {"voxels", thinned->nodes.size()}, {"branches", thin->branches}, {"loops", thin->loops}};
  std::vector<Vec3> samples;
  for (int i = 0; i <= 200; ++i)
    samples.push_back(curve.point(curve.u_min() + (curve.u_max() - curve.u_min()) * i / 200));
  double length = 0;
  for (std::size_t i = 1; i < samples.size(); ++i) length += (samples[i] - samples[i - 1]).norm();
  report["curve"] = {{"control_points", curve.control_points.size()},
                     {"length", length},
                     {"start", vec3(samples.front())},
                     {"end", vec3(samples.back())},
                     {"reverse_subdivision_levels", o.levels}};

  const std::filesystem::path dir(o.out);
  OutputSet files;
  files.add(dir / "skeleton_mcf.obj", skeleton_obj({{"skeleton_mcf", mcf.graph}}));
  if (thinned) files.add(dir / "skeleton_thinning.obj", skeleton_obj({{"skeleton_thinning", *thinned}}));
  const SkeletonGraph curve_line = polyline_graph(samples);
  files.add(dir / "skeleton.obj", skeleton_obj({{"skeleton", curve_line}}));
  // The lines over the mesh: the mesh translucent, the smoothed curve and the flow's graph as thin
  // tubes, under a camera framing the mesh.
  Assembly a;
  const auto [lo, hi] = bounds(mcf.mesh);
  // A volume is seen from the patient's front (ITK's LPS: anterior is -y, head up +z); a mesh as a
  // modeller shows it (y up), from the front and a little to the side.
  a.camera = mesh_input ? frame_bounds(lo, hi, Vec3(0.3, 0.2, 1), Vec3(0, 1, 0))
                        : frame_bounds(lo, hi, Vec3(0, -1, 0), Vec3(0, 0, 1));
  Part surface;
  surface.name = surface.material.name = "structure";
  surface.mesh = mcf.mesh;
  surface.material.base_color = kStructureColor;
  surface.material.base_color.a = 0.35;
  a.parts.push_back(surface);
  const double line_radius = std::max(0.4 * voxel, 0.002 * (hi - lo).norm());
  auto line_part = [&](const std::string& name, const SkeletonGraph& g, const Color& color, double scale) {
    Part p;
    p.name = p.material.name = name;
    p.mesh = edge_tubes(g, scale * line_radius);
    p.material.base_color = color;
    return p;
  };
  a.parts.push_back(line_part("skeleton", curve_line, srgb_to_linear(0.1, 0.3, 0.9), 1.5));
  a.parts.push_back(line_part("skeleton_mcf", mcf.graph, srgb_to_linear(0.95, 0.75, 0.1), 1.0));
  if (thinned)
    a.parts.push_back(
        line_part("skeleton_thinning", polyline_graph(thin->points), srgb_to_linear(0.1, 0.7, 0.3), 1.0));
  add_model_files(files, a, dir, "skeleton", {false, true, false});
  StillOptions so;
  so.spp = o.spp;
  files.add(dir / "skeleton.png", encode_png(render_still(a, so)));
  report["seconds"] = std::chrono::duration<double>(Clock::now() - start).count();
  files.add(dir / "report.json", report.dump(2) + "\n");
  files.commit();
  for (const auto& p : files.paths()) logger().info("wrote {}", p.string());
}

}  // namespace

CommandSpec skeleton_command() {
  return {
      "skeleton", "curve skeletons of a volume's structure or a mesh, cross-checked", [](CLI::App& sub) {
        auto o = std::make_shared<SkeletonOptionsCli>();
        sub.footer(
            "INPUT is a volume (with --labels: NRRD, NIfTI, MetaImage, DICOM directory, INR, VDB, raw) or "
            "a mesh (.obj, .ply, .off, .stl, .gltf, .glb). The structure's mesh is checked and repaired "
            "(duplicate points, degenerate faces, holes of up to 32 edges, the largest component kept) and "
            "skeletonized by CGAL's mean curvature flow; a volume's mask is also thinned (Lee, Kashyap & "
            "Chu 1994). Each skeleton's longest path, spurs pruned and ends extended to the end's "
            "inscribed ball, is compared with the other (Hausdorff and mean distance, in voxels), and the "
            "one used is smoothed by cubic B-spline reverse subdivision. The flow's parameters are --mcf-*, "
            "CGAL's defaults when left out. Writes DIR/skeleton_mcf.obj and "
            "DIR/skeleton_thinning.obj (the skeleton graphs as OBJ lines, world coordinates), "
            "DIR/skeleton.obj (the smoothed curve), DIR/skeleton.glb and DIR/skeleton.png (the lines over "
            "the translucent mesh) and DIR/report.json (agreement, branches, loops, used, the flow's "
            "parameters and repairs).");
        sub.add_option("INPUT", o->input, "volume or mesh file")->required()->type_name("FILE");
        sub.add_option("--labels", o->labels, "the structure's labels (ids or names), comma-separated")
            ->type_name("L,...");
        sub.add_option("--label-file", o->label_file, "labels on the volume's grid, when separate")
            ->type_name("FILE");
        sub.add_option("--label-table", o->label_table, "label names (ITK-SNAP or Slicer table)")
            ->type_name("FILE");
        sub.add_option("--use", o->use,
                       "the skeleton the curve comes from: thinning (default for volumes) or mcf")
            ->type_name("WHICH");
        sub.add_option("--levels", o->levels, "levels of reverse subdivision")
            ->capture_default_str()
            ->type_name("N");
        sub.add_option("--max-disagreement", o->max_disagreement,
                       "warn above this Hausdorff distance, voxels")
            ->capture_default_str()
            ->type_name("VOXELS");
        sub.add_option("--time-limit", o->time_limit, "stop the flow after this long, seconds")
            ->capture_default_str()
            ->type_name("S");
        sub.add_option("--mcf-max-angle", o->mcf.max_triangle_angle_deg,
                       "flow: largest triangle angle before a face is split, degrees (0: CGAL's 110)")
            ->type_name("DEG");
        sub.add_option("--mcf-min-edge", o->mcf.min_edge_length,
                       "flow: shortest edge before it is collapsed (0: CGAL's 0.002 of the diagonal)")
            ->type_name("LEN");
        sub.add_option("--mcf-iterations", o->mcf.max_iterations,
                       "flow: most contraction steps (0: CGAL's 500)")
            ->type_name("N");
        sub.add_option("--mcf-area-factor", o->mcf.area_variation_factor,
                       "flow: converged when the area changes less than this fraction (0: CGAL's 0.0001)")
            ->type_name("F");
        sub.add_option("--mcf-quality", o->mcf.quality_speed_tradeoff,
                       "flow: mesh quality against speed weight (0: CGAL's 0.1)")
            ->type_name("W");
        sub.add_option("--mcf-medial-speed", o->mcf.medially_centered_speed_tradeoff,
                       "flow: medial centring against speed weight (0: CGAL's 0.2)")
            ->type_name("W");
        sub.add_flag("--mcf-not-medial", o->not_medial, "flow: do not pull the skeleton to the medial axis");
        sub.add_option("--spp", o->spp, "samples per pixel of the still")
            ->capture_default_str()
            ->type_name("N");
        sub.add_option("-o,--output", o->out, "output directory")->required()->type_name("DIR");
        return [o] { run_skeleton_command(*o); };
      }};
}

}  // namespace serpentine::cli
