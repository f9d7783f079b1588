// SPDX-License-Identifier: GPL-3.0-or-later
// The position weld (core/mesh.h) against brute force.
#include <gtest/gtest.h>

#include <random>
#include <tuple>

#include "serpentine/core/mesh.h"

namespace serpentine {
namespace {

// The weld's rule, by brute force: each position takes the id of the earliest position within
// `tol` before it, or the next new id.
std::vector<int> brute_force_weld(const std::vector<Vec3>& p, double tol) {
  std::vector<int> id(p.size());
  int count = 0;
  for (std::size_t i = 0; i < p.size(); ++i) {
    id[i] = -1;
    for (std::size_t j = 0; j < i && id[i] < 0; ++j)
      if ((p[j] - p[i]).norm() <= tol) id[i] = id[j];
    if (id[i] < 0) id[i] = count++;
  }
  return id;
}

TEST(Weld, MatchesBruteForceOnClustersChainsAndCellSides) {
  std::mt19937 rng(11);
  for (double tol : {1e-9, 1e-6, 0.05}) {
    SCOPED_TRACE("tolerance " + std::to_string(tol));
    std::uniform_real_distribution<double> unit(-1, 1);
    TriangleMesh m;
    for (int n = 0; n < 600; ++n) {
      const Vec3 base(unit(rng) * 4, unit(rng) * 4, unit(rng) * 4);
      m.positions.push_back(base);
      // Copies and near copies (within and just beyond the tolerance), and chains of near points.
      const int copies = int(rng() % 4);
      for (int c = 0; c < copies; ++c) {
        const Vec3 d = Vec3(unit(rng), unit(rng), unit(rng)).normalized();
        const double r = tol * (rng() % 3 == 0 ? 1.2 : 0.6 * (1 + unit(rng)) / 2);
        m.positions.push_back(m.positions.back() + r * d);
      }
    }
    // Points on the sides of the weld's cells (multiples of 2 and of 16 tolerances), and their
    // neighbours a tolerance away across the side.
    for (int n = 0; n < 200; ++n) {
      const double side = tol * (n % 2 ? 16 : 2) * double(int(rng() % 40) - 20);
      const Vec3 p(side, unit(rng), side + (n % 3) * tol);
      m.positions.push_back(p);
      m.positions.push_back(p + Vec3(tol * (n % 5 == 0 ? 1.0 : 0.999), 0, 0));
      m.positions.push_back(p - Vec3(0, 0, tol * 0.5));
    }
    std::shuffle(m.positions.begin(), m.positions.end(), rng);
    EXPECT_EQ(weld_by_position(m, tol), brute_force_weld(m.positions, tol));
  }
  // Exactly a tolerance apart across a cell's side (found in review: a side test with no room for
  // rounding missed these), and a tolerance of 0 (exact copies only).
  for (const auto& [tol, a, b] : {std::tuple{1.0, 16.0, 15.0}, {0.1, 4.8, 4.7}, {1e-6, 3.2e-5, 3.1e-5}}) {
    TriangleMesh pair;
    pair.positions = {Vec3(a, 0, 0), Vec3(b, 0, 0)};
    EXPECT_EQ(weld_by_position(pair, tol), brute_force_weld(pair.positions, tol))
        << tol << " " << a << " " << b;
  }
  TriangleMesh exact;
  exact.positions = {Vec3(0, 0, 0), Vec3(1, 2, 3), Vec3(0, 0, 0), Vec3(1, 2, 3 + 1e-12)};
  EXPECT_EQ(weld_by_position(exact, 0), (std::vector<int>{0, 1, 0, 2}));
}

// A tetrahedron whose edge AB carries a midpoint M on one side, closed by the zero-area sliver AMB
// (as level sets' meshes have them): closed and manifold, one degenerate triangle, a sphere. With
// the sliver's edges left out, AB, AM and MB were reported as three holes.
TEST(Topology, AZeroAreaSliverKeepsTheSurfaceClosed) {
  TriangleMesh m;
  m.positions = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(0, 1, 0), Vec3(0, 0, 1), Vec3(0.5, 0, 0)};
  m.triangles = {{0, 2, 4}, {4, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}, {0, 4, 1}};
  const MeshTopology t = inspect_topology(m);
  EXPECT_TRUE(t.closed_manifold()) << t.boundary_edges << " boundary, " << t.inconsistent_edges
                                   << " inconsistent";
  EXPECT_EQ(t.degenerate_triangles, 1);
  EXPECT_FALSE(t.watertight());
  EXPECT_EQ(t.euler_characteristic(), 2);
  m.triangles.pop_back();  // without the sliver: three edges with one triangle
  EXPECT_EQ(inspect_topology(m).boundary_edges, 3);
  m.triangles.push_back({0, 4, 4});  // a repeated corner has no edges
  EXPECT_EQ(inspect_topology(m).boundary_edges, 3);
  EXPECT_EQ(inspect_topology(m).degenerate_triangles, 1);
}

}  // namespace
}  // namespace serpentine
