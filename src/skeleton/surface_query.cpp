// SPDX-License-Identifier: GPL-3.0-or-later
// Distances from skeleton points to the structure's surface, by CGAL's AABB tree: the nearest
// point (the inscribed ball's radius) and the first hit along a ray (how far the surface lies
// ahead of a path's end).
#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Simple_cartesian.h>

#include <limits>
#include <vector>

#include "serpentine/skeleton/skeleton.h"

namespace serpentine {
namespace {

using Kernel = CGAL::Simple_cartesian<double>;
using Point = Kernel::Point_3;
using Triangle = Kernel::Triangle_3;
using Iterator = std::vector<Triangle>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<Kernel, Iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<Kernel, Primitive>>;

Point point(const Vec3& v) { return {v.x(), v.y(), v.z()}; }

}  // namespace

struct SurfaceQuery::Impl {
  std::vector<Triangle> triangles;
  Tree tree;
};

SurfaceQuery::SurfaceQuery(const TriangleMesh& mesh) : impl_(std::make_unique<Impl>()) {
  impl_->triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) {
    const Triangle tri(point(mesh.positions[std::size_t(t[0])]), point(mesh.positions[std::size_t(t[1])]),
                       point(mesh.positions[std::size_t(t[2])]));
    if (!tri.is_degenerate()) impl_->triangles.push_back(tri);
  }
  impl_->tree.insert(impl_->triangles.begin(), impl_->triangles.end());
  impl_->tree.build();
  if (!impl_->triangles.empty()) impl_->tree.accelerate_distance_queries();
}

SurfaceQuery::~SurfaceQuery() = default;

bool SurfaceQuery::empty() const { return impl_->triangles.empty(); }

double SurfaceQuery::distance(const Vec3& p) const {
  if (empty()) return std::numeric_limits<double>::infinity();
  return std::sqrt(impl_->tree.squared_distance(point(p)));
}

Vec3 SurfaceQuery::closest(const Vec3& p) const {
  if (empty()) return p;
  const Point q = impl_->tree.closest_point(point(p));
  return {q.x(), q.y(), q.z()};
}

double SurfaceQuery::ahead(const Vec3& p, const Vec3& direction) const {
  if (empty()) return std::numeric_limits<double>::infinity();
  const Kernel::Ray_3 ray(point(p), Kernel::Vector_3(direction.x(), direction.y(), direction.z()));
  double best = std::numeric_limits<double>::infinity();
  std::vector<Tree::Intersection_and_primitive_id<Kernel::Ray_3>::Type> hits;
  impl_->tree.all_intersections(ray, std::back_inserter(hits));
  for (const auto& hit : hits)
    if (const Point* q = boost::get<Point>(&hit.first)) {
      const double d = std::sqrt(CGAL::squared_distance(point(p), *q));
      if (d > 0) best = std::min(best, d);
    }
  return best;
}

}  // namespace serpentine
