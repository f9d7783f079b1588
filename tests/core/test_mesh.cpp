// SPDX-License-Identifier: GPL-3.0-or-later
// The position weld and the edge counts (core/mesh.h) against brute force.
#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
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
    // Over 8192 positions: the weld sorts them into more than one bucket (docs/deformation.md).
    for (int n = 0; n < 3000; ++n) {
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
    // Points on the sides of the weld's cells (multiples of 2, 16 and 256 tolerances: the cells are
    // 256 wide), and their neighbours a tolerance away across the side.
    for (int n = 0; n < 600; ++n) {
      const double side =
          tol * std::array{2.0, 16.0, 256.0}[std::size_t(n % 3)] * double(int(rng() % 40) - 20);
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
  for (const auto& [tol, a, b] : {std::tuple{1.0, 16.0, 15.0},
                                  {0.1, 4.8, 4.7},
                                  {1e-6, 3.2e-5, 3.1e-5},
                                  {1.0, 256.0, 255.0},
                                  {0.1, -25.6, -25.5},
                                  {1e-6, 2.56e-4, 2.55e-4}}) {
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

// The edge counts by brute force: every pair of triangles compared, on welded ids.
MeshTopology brute_force_topology(const TriangleMesh& m) {
  const std::vector<int> id = brute_force_weld(m.positions, 1e-9);
  MeshTopology t;
  for (int v : id) t.vertices = std::max(t.vertices, v + 1);
  std::vector<std::array<int, 3>> faces;
  for (const auto& tri : m.triangles) {
    const std::array<int, 3> w{id[std::size_t(tri[0])], id[std::size_t(tri[1])], id[std::size_t(tri[2])]};
    const Vec3 &a = m.positions[std::size_t(tri[0])], &b = m.positions[std::size_t(tri[1])],
               &c = m.positions[std::size_t(tri[2])];
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2] || (b - a).cross(c - a).norm() == 0)
      ++t.degenerate_triangles;
    if (w[0] != w[1] && w[1] != w[2] && w[0] != w[2]) faces.push_back(w);
  }
  t.faces = int(faces.size());
  std::vector<std::pair<int, int>> seen;  // undirected edges, each once
  for (const auto& f : faces)
    for (int k = 0; k < 3; ++k) {
      const int u = f[std::size_t(k)], v = f[std::size_t((k + 1) % 3)];
      const std::pair<int, int> e{std::min(u, v), std::max(u, v)};
      if (std::find(seen.begin(), seen.end(), e) != seen.end()) continue;
      seen.push_back(e);
      int forward = 0, backward = 0;  // traversals u -> v and v -> u over all faces
      for (const auto& g : faces)
        for (int q = 0; q < 3; ++q) {
          const int a = g[std::size_t(q)], b = g[std::size_t((q + 1) % 3)];
          forward += a == e.first && b == e.second;
          backward += a == e.second && b == e.first;
        }
      const int uses = forward + backward;
      ++t.edges;
      t.boundary_edges += uses == 1;
      t.non_manifold_edges += uses > 2;
      t.inconsistent_edges += uses == 2 && forward != 1;
    }
  return t;
}

// Random soups on a few points (shared, flipped, doubled and tripled edges, repeated corners,
// copies of points to weld, collinear corners) against brute force.
TEST(Topology, MatchesBruteForceOnRandomSoups) {
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    TriangleMesh m;
    const int points = 4 + int(rng() % 8);
    for (int i = 0; i < points; ++i)
      m.positions.emplace_back(double(rng() % 3), double(rng() % 3), double(rng() % 2));
    const int triangles = 1 + int(rng() % 30);
    for (int f = 0; f < triangles; ++f)
      m.triangles.push_back(
          {int(rng() % unsigned(points)), int(rng() % unsigned(points)), int(rng() % unsigned(points))});
    const MeshTopology a = inspect_topology(m), b = brute_force_topology(m);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_EQ(a.vertices, b.vertices);
    EXPECT_EQ(a.edges, b.edges);
    EXPECT_EQ(a.faces, b.faces);
    EXPECT_EQ(a.boundary_edges, b.boundary_edges);
    EXPECT_EQ(a.non_manifold_edges, b.non_manifold_edges);
    EXPECT_EQ(a.inconsistent_edges, b.inconsistent_edges);
    EXPECT_EQ(a.degenerate_triangles, b.degenerate_triangles);
  }
}

}  // namespace
}  // namespace serpentine
