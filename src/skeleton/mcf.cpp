// SPDX-License-Identifier: GPL-3.0-or-later
// Mean curvature flow skeletons (CGAL), and the mesh checks and repairs the flow needs.
//
// GCC 12 with the sanitizers warns of a maybe-uninitialized boost::optional inside CGAL's
// Side_of_triangle_mesh, which the flow instantiates for this file's own kernel type; a false
// positive (CGAL returns an empty optional), silenced for this file.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mean_curvature_flow_skeletonization.h>
#include <CGAL/Polygon_mesh_processing/bbox.h>
#include <CGAL/Polygon_mesh_processing/connected_components.h>
#include <CGAL/Polygon_mesh_processing/manifoldness.h>
#include <CGAL/Polygon_mesh_processing/measure.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/remesh.h>
#include <CGAL/Polygon_mesh_processing/repair_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Polygon_mesh_processing/triangulate_hole.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/Surface_mesh.h>
#include <CGAL/boost/graph/helpers.h>
#include <fmt/format.h>

#include <algorithm>
#include <chrono>

#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/skeleton/skeleton.h"

namespace serpentine {
namespace {

// CGAL's Simple_cartesian<double>, as a type of our own, so that the flow's edge order below may
// be given for the meshes made of it.
struct Kernel : CGAL::Type_equality_wrapper<CGAL::Cartesian_base_no_ref_count<double, Kernel>, Kernel> {};
using Point = Kernel::Point_3;
using Mesh = CGAL::Surface_mesh<Point>;
using Skeletonization = CGAL::Mean_curvature_flow_skeletonization<Mesh>;
using FlowMesh = Skeletonization::Meso_skeleton;
using FlowEdge = boost::graph_traits<FlowMesh>::edge_descriptor;
namespace PMP = CGAL::Polygon_mesh_processing;

// An edge's place in the flow's collapse order: the smaller index of its two halfedges. The flow
// renumbers its halfedges as it goes, and mcf_skeleton numbers them before every step.
std::size_t edge_key(const FlowEdge& e) {
  const auto h = e.halfedge();
  return std::min(h->id(), h->opposite()->id());
}

}  // namespace
}  // namespace serpentine

// CGAL's flow collapses short edges in the order of a std::set of edges, and its edges compare by
// the address of a halfedge on the heap: the skeleton changed from run to run with the allocator's
// state (docs/skeletons.md, "Determinism"). Compared by index, the order is the mesh's own.
template <>
struct std::less<serpentine::FlowEdge> {
  bool operator()(const serpentine::FlowEdge& a, const serpentine::FlowEdge& b) const {
    return serpentine::edge_key(a) < serpentine::edge_key(b);
  }
};

namespace serpentine {
namespace {

// Numbers the flow mesh's halfedges in list order, as the flow's own steps do where they need it,
// so that no two share an index when edges are next collapsed (the ones a split made have none).
void number_halfedges(const Skeletonization& mcs) {
  auto& mesh = const_cast<FlowMesh&>(mcs.meso_skeleton());
  std::size_t i = 0;
  for (auto h = mesh.halfedges_begin(); h != mesh.halfedges_end(); ++h) h->id() = i++;
}

// A boundary loop's centre (by edge length), Newell's normal of its polygon and its size.
OpenEnd open_end(const Mesh& mesh, Mesh::Halfedge_index border) {
  OpenEnd o;
  std::vector<Vec3> loop;
  for (const auto h : CGAL::halfedges_around_face(border, mesh)) {
    const Point& p = mesh.point(mesh.target(h));
    loop.emplace_back(p.x(), p.y(), p.z());
  }
  double length = 0;
  Vec3 newell = Vec3::Zero();
  for (std::size_t i = 0; i < loop.size(); ++i) {
    const Vec3& a = loop[i];
    const Vec3& b = loop[(i + 1) % loop.size()];
    const double l = (b - a).norm();
    o.centre += 0.5 * l * (a + b), length += l;
    newell += a.cross(b);
  }
  o.centre /= std::max(length, 1e-300);
  o.normal = newell.normalized();
  for (const Vec3& p : loop) o.radius += (p - o.centre).norm() / double(loop.size());
  o.edges = loop.size();
  return o;
}

}  // namespace

McfResult mcf_skeleton(const TriangleMesh& input, const McfParams& params, const std::string& source,
                       double max_cap_share) {
  McfResult result;
  MeshRepair& repair = result.repair;
  // A soup first: merge duplicate points, drop degenerate and duplicate faces, orient.
  std::vector<Point> points;
  for (const Vec3& p : input.positions) {
    if (!p.allFinite()) throw InputError(source, "vertices", "finite vertex coordinates expected");
    points.emplace_back(p.x(), p.y(), p.z());
  }
  std::vector<std::vector<std::size_t>> polygons;
  for (const auto& t : input.triangles)
    polygons.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
  const std::size_t points_before = points.size(), faces_before = polygons.size();
  PMP::repair_polygon_soup(points, polygons);
  repair.merged_vertices = points_before - std::min(points_before, points.size());
  repair.removed_faces = faces_before - std::min(faces_before, polygons.size());
  if (!PMP::orient_polygon_soup(points, polygons))
    repair.warnings.push_back("some vertices were duplicated to make the mesh orientable and manifold");
  Mesh mesh;
  PMP::polygon_soup_to_polygon_mesh(points, polygons, mesh);
  // Keep the largest component.
  auto component = mesh.add_property_map<Mesh::Face_index, std::size_t>("f:component").first;
  const std::size_t components_before = PMP::connected_components(mesh, component);
  if (components_before > 1) {
    PMP::keep_largest_connected_components(mesh, 1);
    mesh.remove_property_map(component);
    mesh.collect_garbage();
    repair.dropped_components = components_before - 1;
    repair.warnings.push_back(fmt::format("kept the largest of {} connected components", components_before));
  }
  // Every boundary loop is capped by a refined, faired patch, and kept as an open end; caps that
  // outweigh what they close (an open sheet, a trough) are refused.
  std::vector<Mesh::Halfedge_index> borders;
  PMP::extract_boundary_cycles(mesh, std::back_inserter(borders));
  const double area_before = borders.empty() ? 0 : PMP::area(mesh);
  double capped = 0;
  for (const auto h : borders) {
    const OpenEnd end = open_end(mesh, h);
    std::vector<Mesh::Face_index> patch;
    std::vector<Mesh::Vertex_index> added;
    PMP::triangulate_refine_and_fair_hole(mesh, h, std::back_inserter(patch), std::back_inserter(added));
    for (const auto f : patch) capped += PMP::face_area(f, mesh);
    repair.open_ends.push_back(end);
    ++repair.filled_holes;
  }
  if (capped > max_cap_share * area_before)
    throw InputError(source, "mesh",
                     fmt::format("a closed mesh, or a tube open at its ends, expected: capping its {} "
                                 "open boundaries takes {:.0f}% of its area (set structure.axis)",
                                 borders.size(), 100 * capped / area_before));
  if (!borders.empty())
    repair.warnings.push_back(fmt::format("capped {} open boundar{} (taken as the structure's ends)",
                                          borders.size(), borders.size() == 1 ? "y" : "ies"));
  std::vector<Mesh::Halfedge_index> non_manifold;
  PMP::non_manifold_vertices(mesh, std::back_inserter(non_manifold));
  if (!non_manifold.empty())
    throw InputError(source, "mesh",
                     fmt::format("a 2-manifold mesh expected: {} vertices are shared by separate sheets "
                                 "(set structure.axis)",
                                 non_manifold.size()));
  if (!CGAL::is_closed(mesh) || !CGAL::is_triangle_mesh(mesh) || mesh.number_of_faces() < 4)
    throw InputError(source, "mesh", "a closed triangle mesh expected after repair");
  // A mesh that passes through itself: a few crossings (CGAL's cow has 101 pairs of faces in
  // 5,804) are warned of; more than 5% of the faces is a broken mesh, refused.
  {
    // With exact predicates: this file's inexact kernel took adjacent coplanar faces (a mask's
    // flat staircase meshed on its own voxels) for crossings, a third of a capsule's faces.
    using Exact = CGAL::Exact_predicates_inexact_constructions_kernel;
    using ExactMesh = CGAL::Surface_mesh<Exact::Point_3>;
    ExactMesh exact;
    std::vector<ExactMesh::Vertex_index> to_exact(mesh.number_of_vertices() +
                                                  mesh.number_of_removed_vertices());
    for (const auto v : mesh.vertices()) {
      const Point& p = mesh.point(v);
      to_exact[std::size_t(v)] = exact.add_vertex(Exact::Point_3(p.x(), p.y(), p.z()));
    }
    for (const auto f : mesh.faces()) {
      std::vector<ExactMesh::Vertex_index> corners;
      for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
        corners.push_back(to_exact[std::size_t(v)]);
      exact.add_face(corners);
    }
    std::vector<std::pair<ExactMesh::Face_index, ExactMesh::Face_index>> crossing;
    PMP::self_intersections(exact, std::back_inserter(crossing));
    std::vector<ExactMesh::Face_index> faces_crossing;
    for (const auto& [f, g] : crossing) faces_crossing.push_back(f), faces_crossing.push_back(g);
    std::sort(faces_crossing.begin(), faces_crossing.end());
    faces_crossing.erase(std::unique(faces_crossing.begin(), faces_crossing.end()), faces_crossing.end());
    const double share =
        double(faces_crossing.size()) / double(std::max<std::size_t>(1, mesh.number_of_faces()));
    if (share > 0.05)
      throw InputError(source, "mesh",
                       fmt::format("a mesh that does not pass through itself expected: {:.0f}% of its faces "
                                   "cross others (set structure.axis)",
                                   100 * share));
    if (!crossing.empty())
      repair.warnings.push_back(fmt::format(
          "the mesh passes through itself at {} pairs of faces; its skeleton may cut across there",
          crossing.size()));
  }
  if (!PMP::is_outward_oriented(mesh)) PMP::reverse_face_orientations(mesh);
  // The flow needs triangles small against the shape: a coarse mesh (a CAD pipe of two rings of
  // vertices, edges a tenth of its diagonal long) is remeshed isotropically to edges of 1/60 of its
  // diagonal first.
  {
    const CGAL::Bbox_3 box = PMP::bbox(mesh);
    const double diagonal =
        std::sqrt(CGAL::square(box.xmax() - box.xmin()) + CGAL::square(box.ymax() - box.ymin()) +
                  CGAL::square(box.zmax() - box.zmin()));
    double longest = 0;
    for (const auto e : mesh.edges()) longest = std::max(longest, PMP::edge_length(e, mesh));
    const double target = diagonal / 60;
    if (longest > diagonal / 10) {
      PMP::isotropic_remeshing(faces(mesh), target, mesh, CGAL::parameters::number_of_iterations(3));
      mesh.collect_garbage();
      repair.warnings.push_back(
          fmt::format("remeshed to edges of {:.3g} (the longest was {:.3g})", target, longest));
    }
  }
  for (const auto v : mesh.vertices()) {
    const Point& p = mesh.point(v);
    result.mesh.positions.emplace_back(p.x(), p.y(), p.z());
  }
  for (const auto f : mesh.faces()) {
    std::array<int, 3> t{};
    int i = 0;
    for (const auto v : CGAL::vertices_around_face(mesh.halfedge(f), mesh))
      t[std::size_t(i++)] = int(v.idx());
    result.mesh.triangles.push_back(t);
  }

  Skeletonization mcs(mesh);
  if (params.max_triangle_angle_deg > 0)
    mcs.set_max_triangle_angle(params.max_triangle_angle_deg * CGAL_PI / 180);
  if (params.min_edge_length > 0) mcs.set_min_edge_length(params.min_edge_length);
  if (params.max_iterations > 0) mcs.set_max_iterations(std::size_t(params.max_iterations));
  if (params.area_variation_factor > 0) mcs.set_area_variation_factor(params.area_variation_factor);
  if (params.quality_speed_tradeoff > 0) mcs.set_quality_speed_tradeoff(params.quality_speed_tradeoff);
  if (params.medially_centered) mcs.set_is_medially_centered(*params.medially_centered);
  if (params.medially_centered_speed_tradeoff > 0)
    mcs.set_medially_centered_speed_tradeoff(params.medially_centered_speed_tradeoff);
  McfParams& used = result.used;
  used.max_triangle_angle_deg = mcs.max_triangle_angle() * 180 / CGAL_PI;
  used.min_edge_length = mcs.min_edge_length();
  used.max_iterations = int(mcs.max_iterations());
  used.area_variation_factor = mcs.area_variation_factor();
  used.quality_speed_tradeoff = mcs.quality_speed_tradeoff();
  used.medially_centered = mcs.is_medially_centered();
  used.medially_centered_speed_tradeoff = mcs.medially_centered_speed_tradeoff();
  used.time_limit_s = params.time_limit_s;

  // contract_until_convergence, with the time bounded as well as the iterations.
  const double original_area = PMP::area(mesh);
  const auto start = std::chrono::steady_clock::now();
  double last_area = 0;
  for (result.iterations = 0; result.iterations < used.max_iterations;) {
    number_halfedges(mcs);
    mcs.contract();
    ++result.iterations;
    const double area = PMP::area(mcs.meso_skeleton());
    if (std::abs(last_area - area) / original_area < used.area_variation_factor) {
      result.converged = true;
      break;
    }
    last_area = area;
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed > params.time_limit_s)
      throw InputError(
          source, "mesh",
          fmt::format("a mesh the flow contracts within {} s expected (stopped after {} iterations)",
                      params.time_limit_s, result.iterations));
  }
  Skeletonization::Skeleton skeleton;
  mcs.convert_to_skeleton(skeleton);
  // Correspondence: vertex indices of the repaired mesh (result.mesh).
  SkeletonGraph& g = result.graph;
  for (const auto v : CGAL::make_range(vertices(skeleton))) {
    const Point& p = skeleton[v].point;
    g.nodes.emplace_back(p.x(), p.y(), p.z());
    std::vector<int> from;
    for (const auto mv : skeleton[v].vertices) from.push_back(int(mv.idx()));
    g.correspondence.push_back(std::move(from));
  }
  for (const auto e : CGAL::make_range(edges(skeleton)))
    g.edges.emplace_back(int(boost::source(e, skeleton)), int(boost::target(e, skeleton)));
  if (g.nodes.empty()) throw InputError(source, "mesh", "a mesh whose skeleton is not empty expected");
  return result;
}

}  // namespace serpentine
