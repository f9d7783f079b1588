// SPDX-License-Identifier: GPL-3.0-or-later
// Meshing a mask straight from its voxels (docs/volumes.md, "Meshing a mask"), against brute force
// (the winding number of every voxel centre), the analytic sphere and the level-set route.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <random>

#include "serpentine/core/error.h"
#include "serpentine/volume/level_set.h"
#include "serpentine/volume/mask_mesh.h"
#include "serpentine/volume/samples.h"

namespace serpentine {
namespace {

// The winding number of a closed mesh around p (the solid angles of its triangles over 4 pi, by
// Van Oosterom and Strackee): 1 inside, 0 outside.
double winding_number(const TriangleMesh& mesh, const Vec3& p) {
  double total = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3 a = mesh.positions[std::size_t(t[0])] - p, b = mesh.positions[std::size_t(t[1])] - p,
               c = mesh.positions[std::size_t(t[2])] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    total += 2 * std::atan2(numerator, denominator);
  }
  return total / (4 * kPi);
}

// Vertices whose triangles do not form one disk around them (the link is not a single cycle).
int non_manifold_vertices(const TriangleMesh& mesh) {
  std::vector<std::map<int, int>> next(mesh.positions.size());
  std::vector<int> degree(mesh.positions.size(), 0);
  int bad = 0;
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) {
      auto& link = next[std::size_t(t[std::size_t(c)])];
      if (!link.emplace(t[std::size_t((c + 1) % 3)], t[std::size_t((c + 2) % 3)]).second) ++bad;
      ++degree[std::size_t(t[std::size_t(c)])];
    }
  for (std::size_t v = 0; v < next.size(); ++v) {
    if (next[v].empty()) continue;
    const int start = next[v].begin()->first;
    int x = start, steps = 0;
    do {
      const auto it = next[v].find(x);
      if (it == next[v].end()) break;
      x = it->second;
      ++steps;
    } while (x != start && steps <= degree[v]);
    if (x != start || steps != degree[v]) ++bad;
  }
  return bad;
}

TEST(MaskMesh, RandomMasksAreClosedManifoldsAroundExactlyTheirVoxels) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 24; ++trial) {
    Volume mask;
    mask.geometry.dims = {7, 6, 5};
    mask.geometry.spacing = Vec3(1.0, 0.7, 1.3);
    mask.geometry.origin = Vec3(-2, 3, 1);
    const double density = 0.2 + 0.5 * (trial % 6) / 5.0;
    std::bernoulli_distribution inside(density);
    mask.values.resize(mask.geometry.voxel_count());
    for (float& v : mask.values) v = inside(rng) ? 1.0f : 0.0f;
    for (int smoothing : {0, 1}) {
      MaskMeshOptions options;
      options.smoothing = smoothing;
      const TriangleMesh mesh = mesh_mask(mask, 0.5, options);
      SCOPED_TRACE("trial " + std::to_string(trial) + ", smoothing " + std::to_string(smoothing));
      const MeshTopology topo = inspect_topology(mesh);
      EXPECT_TRUE(topo.watertight()) << topo.boundary_edges << " boundary, " << topo.non_manifold_edges
                                     << " non-manifold, " << topo.inconsistent_edges
                                     << " inconsistent edges, " << topo.degenerate_triangles
                                     << " degenerate triangles";
      EXPECT_EQ(non_manifold_vertices(mesh), 0);
      ASSERT_EQ(mesh.normals.size(), mesh.positions.size());
      // Every voxel centre lies on its own side: the vertices stay strictly within their edges.
      const auto& d = mask.geometry.dims;
      for (int k = 0; k < d[2]; ++k)
        for (int j = 0; j < d[1]; ++j)
          for (int i = 0; i < d[0]; ++i) {
            const double w = winding_number(mesh, mask.geometry.index_to_world(Vec3(i, j, k)));
            ASSERT_NEAR(w, mask.at(i, j, k), 1e-6) << "voxel " << i << " " << j << " " << k;
          }
    }
  }
}

TEST(MaskMesh, SphereOnAnisotropicRotatedVoxels) {
  const SampleVolume sphere = make_sample("sphere");
  const SphereTruth truth = sphere_truth(sphere);
  Volume mask = sphere.labels;
  for (float& v : mask.values) v = v == 1 ? 1.0f : 0.0f;
  const double voxel = mask.geometry.spacing.maxCoeff();
  for (bool mirrored : {false, true}) {
    Volume m = mask;
    if (mirrored) m.geometry.direction.col(2) *= -1;  // left-handed: the winding must still face out
    // The mirrored sphere's centre: the image of the truth's through the placements.
    const Vec3 centre = m.geometry.index_to_world(mask.geometry.world_to_index(truth.centre));
    for (int smoothing : {0, 1}) {
      MaskMeshOptions options;
      options.smoothing = smoothing;
      const TriangleMesh mesh = mesh_mask(m, 0.5, options);
      SCOPED_TRACE(std::string(mirrored ? "mirrored" : "as read") + ", smoothing " +
                   std::to_string(smoothing));
      double worst = 0, mean = 0, facing = 0, least_facing = 1;
      for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
        const Vec3 d = mesh.positions[v] - centre;
        worst = std::max(worst, std::abs(d.norm() - truth.radius));
        mean += std::abs(d.norm() - truth.radius) / double(mesh.positions.size());
        const double f = mesh.normals[v].dot(d.normalized());
        facing += f / double(mesh.positions.size()), least_facing = std::min(least_facing, f);
      }
      // Measured: normals 0.986 on average (least 0.67) smoothed, 0.956 (0.46) raw; radius errors
      // 0.12 mm on average (worst 0.64) smoothed, 0.21 (0.79) raw, the voxels 0.8 to 1.5 mm.
      EXPECT_GT(least_facing, smoothing ? 0.6 : 0.4);
      EXPECT_GT(facing, smoothing ? 0.98 : 0.95);
      EXPECT_LT(worst, voxel);
      EXPECT_LT(mean, smoothing ? 0.15 : 0.3);
      const MeshTopology topo = inspect_topology(mesh);
      EXPECT_TRUE(topo.watertight());
      EXPECT_EQ(topo.euler_characteristic(), 2);
      EXPECT_NEAR(signed_volume(mesh) / (4.0 / 3 * kPi * std::pow(truth.radius, 3)), 1.0, 0.05);
    }
  }
}

TEST(MaskMesh, AgreesWithTheLevelSetRoute) {
  // The same hollow ball through both routes: the direct mesh's vertices lie on the level set's
  // zero surface within a voxel, and its volume is the nearer to the analytic one.
  Volume mask;
  mask.geometry.dims = {40, 36, 44};
  mask.values.resize(mask.geometry.voxel_count());
  const Vec3 c(19.2, 17.6, 21.9);
  for (int k = 0; k < 44; ++k)
    for (int j = 0; j < 36; ++j)
      for (int i = 0; i < 40; ++i) {
        const Vec3 p(i, j, k);
        // A ball with a cavity: the direct route keeps it hollow as the level set does.
        const double r = (p - c).norm();
        mask.values[mask.index(i, j, k)] = r <= 14.5 && r >= 6.2 ? 1.0f : 0.0f;
      }
  const LevelSet ls = level_set_from_mask(mask);
  const TriangleMesh level_set_mesh = mesh_level_set(ls);
  const TriangleMesh direct = mesh_mask(mask, 0.5);
  double worst = 0;
  for (const Vec3& p : direct.positions) worst = std::max(worst, std::abs(ls.distance(p)));
  EXPECT_LT(worst, 1.0);
  // Measured: 11692 direct, 11323 by the level set (its smoothing shrinks), 11772 analytic.
  const double shell = 4.0 / 3 * kPi * (std::pow(14.5, 3) - std::pow(6.2, 3));
  EXPECT_NEAR(signed_volume(direct) / shell, 1.0, 0.015);
  EXPECT_LT(std::abs(signed_volume(direct) - shell), std::abs(signed_volume(level_set_mesh) - shell));
  EXPECT_EQ(inspect_topology(direct).euler_characteristic(), 4);  // two spheres: the outside and the cavity
}

// Bytes take their own paths (rows skipped 32 and 8 bytes at a time, bits set 16 at a step);
// floats take the plain loops. The same masks, with empty slices and rows and rows of widths that
// are no multiple of 8, mesh to the same vertices and triangles either way, 0/1 at 0.5 and 0/255
// at 127.5.
TEST(MaskMesh, BytesAndFloatsTakeTheSameVoxels) {
  std::mt19937 rng(11);
  for (const double fill : {0.3, 0.01}) {
    Volume v;
    v.geometry.dims = {143, 21, 19};
    v.type = ScalarType::u8;
    std::vector<std::uint8_t> ones(v.geometry.voxel_count()), full(ones.size());
    std::bernoulli_distribution in(fill);
    for (int k = 0; k < 19; ++k)
      for (int j = 0; j < 21; ++j)
        for (int i = 0; i < 143; ++i) {
          const std::size_t at = v.index(i, j, k);
          ones[at] = k != 5 && j != 7 && in(rng) ? 1 : 0;
          full[at] = std::uint8_t(255 * ones[at]);
        }
    v.values.assign(ones.begin(), ones.end());
    const TriangleMesh floats = mesh_mask(v, 0.5);
    for (const auto& [bytes, iso] : {std::pair{&ones, 0.5}, std::pair{&full, 127.5}}) {
      const TriangleMesh m = mesh_mask(bytes->data(), v.geometry, iso);
      ASSERT_FALSE(m.triangles.empty());
      EXPECT_EQ(m.positions, floats.positions) << fill << " at " << iso;
      EXPECT_EQ(m.triangles, floats.triangles) << fill << " at " << iso;
    }
  }
}

TEST(MaskMesh, BytesAtOrAboveTheIsoValue) {
  // Bytes: 0, 100 and 200; iso 100 takes two of them, 150 one, 250 none.
  VolumeGeometry g;
  g.dims = {4, 3, 3};
  std::vector<std::uint8_t> bytes(36, 0);
  bytes[1 + 4 * (1 + 3 * 1)] = 100;
  bytes[2 + 4 * (1 + 3 * 1)] = 200;
  MaskMeshOptions raw;
  raw.smoothing = 0;
  // One voxel is an octahedron of edge midpoints: 8 triangles, volume 4/3 (1/2)^3.
  EXPECT_EQ(mesh_mask(bytes.data(), g, 150, raw).triangles.size(), 8u);
  EXPECT_NEAR(signed_volume(mesh_mask(bytes.data(), g, 150, raw)), 4.0 / 3 / 8, 1e-12);
  EXPECT_GT(mesh_mask(bytes.data(), g, 100, raw).triangles.size(), 8u);
  EXPECT_TRUE(mesh_mask(bytes.data(), g, 250, raw).triangles.empty());
  // The most passes, and one more.
  MaskMeshOptions most;
  most.smoothing = kMaskMeshMaxSmoothing;
  EXPECT_TRUE(inspect_topology(mesh_mask(bytes.data(), g, 100, most)).watertight());
  most.smoothing = kMaskMeshMaxSmoothing + 1;
  EXPECT_THROW(mesh_mask(bytes.data(), g, 100, most), InputError);
  EXPECT_THROW(mesh_mask(bytes.data(), g, std::nan(""), raw), InputError);  // found in review: a NaN cast
}

}  // namespace
}  // namespace serpentine
