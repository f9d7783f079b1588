// SPDX-License-Identifier: GPL-3.0-or-later
// `serpentine skeleton`'s job: the skeleton sequence, its report and its figure.
#include "serpentine/pipeline/skeleton_figure.h"

#include <Eigen/Geometry>
#include <chrono>
#include <nlohmann/json.hpp>

#include "serpentine/core/log.h"
#include "serpentine/exporters/png.h"
#include "serpentine/pipeline/illustration.h"
#include "serpentine/pipeline/steps.h"
#include "serpentine/render/still.h"

namespace serpentine {
namespace {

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

nlohmann::json skeleton_report(const SkeletonFigure& f, double seconds) {
  const StructureSkeleton& k = f.skeleton;
  const McfResult& mcf = *k.flow;
  nlohmann::json report;
  report["input"] = f.input;
  report["used"] = skeleton_method_name(k.used);
  report["reason"] = k.reason;
  report["branches"] = k.path.branches;
  report["branch_nodes"] = k.path.branch_nodes;
  nlohmann::json ends = nlohmann::json::array();
  for (const PathEnd& e : k.ends)
    ends.push_back({{"kind", path_end_name(e.kind)}, {"point", vec3(e.point)}, {"radius", e.radius}});
  report["ends"] = ends;
  auto medial = [&](const std::optional<Medialness>& m) -> nlohmann::json {
    if (!m) return nullptr;
    return {{"off_centre_mean_voxels", m->off_centre_mean / k.voxel},
            {"off_centre_max_voxels", m->off_centre_max / k.voxel},
            {"radius_spread", m->radius_spread}};
  };
  report["medialness"] = {{"mcf", medial(k.flow_medialness)}, {"thinning", medial(k.thin_medialness)}};
  report["loops"] = k.path.loops;
  report["components"] = k.path.components;
  report["spur_length"] = k.spur_length;
  report["voxel"] = k.voxel;
  report["agreement"] = nullptr;
  if (k.agreement)
    report["agreement"] = {{"hausdorff_voxels", k.agreement->hausdorff / k.voxel},
                           {"mean_voxels", k.agreement->mean / k.voxel}};
  nlohmann::json open_ends = nlohmann::json::array();
  for (const OpenEnd& o : mcf.repair.open_ends)
    open_ends.push_back({{"centre", vec3(o.centre)}, {"radius", o.radius}, {"edges", o.edges}});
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
                     {"open_ends", open_ends},
                     {"dropped_components", mcf.repair.dropped_components},
                     {"warnings", mcf.repair.warnings}}}};
  if (k.thinned)
    report["thinning"] = {{"voxels", k.thinned->nodes.size()},
                          {"branches", k.thin_path->branches},
                          {"branch_nodes", k.thin_path->branch_nodes},
                          {"loops", k.thin_path->loops}};
  double length = 0;
  for (std::size_t i = 1; i < f.samples.size(); ++i) length += (f.samples[i] - f.samples[i - 1]).norm();
  report["curve"] = {{"control_points", k.curve.control_points.size()},
                     {"length", length},
                     {"start", vec3(f.samples.front())},
                     {"end", vec3(f.samples.back())},
                     {"reverse_subdivision_levels", f.levels}};
  report["seconds"] = seconds;
  return report;
}

}  // namespace

SkeletonFigure skeleton_figure(const TriangleMesh& mesh, const Volume* mask, double voxel, bool volume_input,
                               const std::string& input, const SkeletonOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  SkeletonOptions o = options;
  o.cross_check = true;  // the flow always runs; a volume's mask is thinned too
  SkeletonFigure f;
  f.input = input;
  f.levels = o.levels;
  f.skeleton = structure_skeleton(mesh, mask, voxel, input, o);
  const StructureSkeleton& k = f.skeleton;
  logger().info("mean curvature flow: {} iterations, {} nodes", k.flow->iterations,
                k.flow->graph.nodes.size());
  if (k.thinned) logger().info("thinning: {} voxels", k.thinned->nodes.size());
  for (const std::string& w : k.warnings) logger().warn("{}: {}", input, w);
  for (int i = 0; i <= 200; ++i)
    f.samples.push_back(k.curve.point(k.curve.u_min() + (k.curve.u_max() - k.curve.u_min()) * i / 200));

  // The lines over the mesh: the mesh translucent, the smoothed curve and the flow's graph as thin
  // tubes, under a camera framing the mesh.
  Assembly& a = f.assembly;
  const TriangleMesh& surface = k.flow->mesh;
  const auto [lo, hi] = bounds(surface);
  // A volume is seen from the patient's front (ITK's LPS: anterior is -y, head up +z); a mesh as a
  // modeller shows it (y up), from the front and a little to the side.
  a.camera = volume_input ? frame_bounds(lo, hi, Vec3(0, -1, 0), Vec3(0, 0, 1))
                          : frame_bounds(lo, hi, Vec3(0.3, 0.2, 1), Vec3(0, 1, 0));
  Part shown;
  shown.name = shown.material.name = "structure";
  shown.mesh = surface;
  shown.material.base_color = kStructureColor;
  shown.material.base_color.a = 0.35;
  a.parts.push_back(shown);
  const double line_radius = std::max(0.4 * k.voxel, 0.002 * (hi - lo).norm());
  auto line_part = [&](const std::string& name, const SkeletonGraph& g, const Color& color, double scale) {
    Part p;
    p.name = p.material.name = name;
    p.mesh = edge_tubes(g, scale * line_radius);
    p.material.base_color = color;
    return p;
  };
  a.parts.push_back(line_part("skeleton", polyline_graph(f.samples), srgb_to_linear(0.1, 0.3, 0.9), 1.5));
  a.parts.push_back(line_part("skeleton_mcf", k.flow->graph, srgb_to_linear(0.95, 0.75, 0.1), 1.0));
  if (k.thin_path)
    a.parts.push_back(line_part("skeleton_thinning", polyline_graph(k.thin_path->points),
                                srgb_to_linear(0.1, 0.7, 0.3), 1.0));
  f.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return f;
}

OutputSet skeleton_files(const SkeletonFigure& f, const std::filesystem::path& dir, int spp) {
  const auto start = std::chrono::steady_clock::now();
  OutputSet files;
  files.add(dir / "skeleton_mcf.obj", skeleton_obj({{"skeleton_mcf", f.skeleton.flow->graph}}));
  if (f.skeleton.thinned)
    files.add(dir / "skeleton_thinning.obj", skeleton_obj({{"skeleton_thinning", *f.skeleton.thinned}}));
  files.add(dir / "skeleton.obj", skeleton_obj({{"skeleton", polyline_graph(f.samples)}}));
  add_model_files(files, f.assembly, dir, "skeleton", {false, true, false});
  StillOptions so;
  so.spp = spp;
  files.add(dir / "skeleton.png", encode_png(render_still(f.assembly, so)));
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  files.add(dir / "report.json", skeleton_report(f, f.seconds + seconds).dump(2) + "\n");
  return files;
}

}  // namespace serpentine
