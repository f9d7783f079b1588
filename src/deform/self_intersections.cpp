// SPDX-License-Identifier: GPL-3.0-or-later
// The self-intersection count of a deformed mesh, by CGAL's Polygon_mesh_processing (the only file
// of the deform stage that sees CGAL).
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Polygon_mesh_processing/orient_polygon_soup.h>
#include <CGAL/Polygon_mesh_processing/polygon_soup_to_polygon_mesh.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>

#include <iterator>
#include <utility>

#include "serpentine/deform/deform.h"

namespace serpentine {

std::size_t self_intersections(const TriangleMesh& mesh, std::size_t limit) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Face = CGAL::Surface_mesh<K::Point_3>::Face_index;
  namespace PMP = CGAL::Polygon_mesh_processing;
  const TriangleMesh w = welded(mesh);
  std::vector<K::Point_3> points;
  points.reserve(w.positions.size());
  for (const Vec3& p : w.positions) points.emplace_back(p.x(), p.y(), p.z());
  std::vector<std::vector<std::size_t>> faces;
  faces.reserve(w.triangles.size());
  for (const auto& t : w.triangles)
    faces.push_back({std::size_t(t[0]), std::size_t(t[1]), std::size_t(t[2])});
  PMP::orient_polygon_soup(points, faces);  // duplicates non-manifold vertices so the surface can be built
  CGAL::Surface_mesh<K::Point_3> sm;
  PMP::polygon_soup_to_polygon_mesh(points, faces, sm);
  // Counted up to `limit` pairs: a tangled result has pairs by the million, and a count past a
  // few thousand says nothing more, so the search stops there (the iterator throws to end it).
  struct Enough {};
  struct Counter {
    std::size_t* n;
    std::size_t limit;
    Counter& operator*() { return *this; }
    Counter& operator++() { return *this; }
    Counter operator++(int) { return *this; }
    Counter& operator=(const std::pair<Face, Face>&) {
      if (++*n >= limit) throw Enough{};
      return *this;
    }
  };
  std::size_t count = 0;
  try {
    PMP::self_intersections(sm, Counter{&count, limit});
  } catch (const Enough&) {
  }
  return count;
}

}  // namespace serpentine
