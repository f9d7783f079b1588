// SPDX-License-Identifier: GPL-3.0-or-later
// The volume stage against analytic shapes, direct counts and round trips.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "scratch_files.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/volume/level_set.h"
#include "serpentine/volume/samples.h"
#include "serpentine/volume/surface.h"
#include "serpentine/volume/volume_io.h"

namespace serpentine {
namespace {

namespace fs = std::filesystem;

using test::scratch;
using test::write_volume;

void expect_same_geometry(const VolumeGeometry& a, const VolumeGeometry& b, double tol) {
  EXPECT_EQ(a.dims, b.dims);
  EXPECT_LT((a.spacing - b.spacing).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((a.origin - b.origin).cwiseAbs().maxCoeff(), tol);
  EXPECT_LT((a.direction - b.direction).cwiseAbs().maxCoeff(), tol);
}

TEST(VolumeGeometry, IndexAndWorldAreInverse) {
  VolumeGeometry g;
  g.dims = {4, 5, 6};
  g.spacing = Vec3(0.5, 1.5, 2.0);
  g.origin = Vec3(10, -3, 7);
  g.direction = Eigen::AngleAxisd(0.7, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  const Vec3 ijk(1.25, 3.5, -0.75);
  EXPECT_LT((g.world_to_index(g.index_to_world(ijk)) - ijk).norm(), 1e-12);
  // One step along i moves spacing[0] along the first direction column.
  EXPECT_LT((g.index_to_world(Vec3(1, 0, 0)) - g.origin - 0.5 * g.direction.col(0)).norm(), 1e-12);
}

TEST(Volume, TrilinearSampleIsExactOnLinearFields) {
  Volume v;
  v.geometry.dims = {3, 4, 5};
  v.values.resize(v.geometry.voxel_count());
  for (int k = 0; k < 5; ++k)
    for (int j = 0; j < 4; ++j)
      for (int i = 0; i < 3; ++i) v.values[v.index(i, j, k)] = float(2 * i - j + 3 * k);
  EXPECT_NEAR(v.sample(Vec3(1.5, 2.25, 3.75), -1), 2 * 1.5 - 2.25 + 3 * 3.75, 1e-5);
  EXPECT_EQ(v.sample(Vec3(-2, 0, 0), -7), -7);
}

// The analytic truth of the issue: a sphere on anisotropic, rotated voxels, through an NRRD file.
TEST(LevelSet, SphereOnAnisotropicRotatedVoxelsMeshesToTheSphere) {
  const SampleVolume sphere = make_sample("sphere");
  const SphereTruth truth = sphere_truth(sphere);
  const Volume read = read_volume(write_volume(sphere.labels, "sphere.nrrd"));
  expect_same_geometry(read.geometry, sphere.labels.geometry, 1e-9);
  ASSERT_EQ(read.values, sphere.labels.values);

  MaskSpec spec;
  spec.labels = {1};
  const Volume mask = make_mask(nullptr, &read, spec, "sphere.nrrd");
  const LevelSet ls = level_set_from_mask(mask);
  EXPECT_NEAR(ls.voxel_size(), 0.8, 1e-12);  // the smallest spacing
  const TriangleMesh mesh = mesh_level_set(ls);
  ASSERT_GT(mesh.triangles.size(), 1000u);
  const double voxel = sphere.labels.geometry.spacing.maxCoeff();
  double worst = 0, mean = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3 d = mesh.positions[v] - truth.centre;
    worst = std::max(worst, std::abs(d.norm() - truth.radius));
    mean += std::abs(d.norm() - truth.radius) / mesh.positions.size();
    EXPECT_GT(mesh.normals[v].dot(d.normalized()), 0.95) << "normal " << v << " is not the sphere's";
  }
  EXPECT_LT(worst, voxel) << "a vertex is more than one voxel off the analytic sphere";
  EXPECT_LT(mean, 0.25) << "the surface is off the sphere on average";
  // The surface is closed and manifold, its enclosed volume near 4/3 pi r^3 (staircase within 5%).
  const MeshTopology topo = inspect_topology(mesh);
  EXPECT_TRUE(topo.watertight()) << topo.boundary_edges << " boundary, " << topo.non_manifold_edges
                                 << " non-manifold edges";
  EXPECT_EQ(topo.euler_characteristic(), 2);
  EXPECT_NEAR(signed_volume(mesh) / (4.0 / 3 * kPi * std::pow(truth.radius, 3)), 1.0, 0.05);
  // The level set's zero crossing is on the sphere too, and it is a signed distance in mm.
  EXPECT_NEAR(ls.distance(truth.centre + Vec3(truth.radius, 0, 0)), 0.0, voxel);
  EXPECT_NEAR(ls.distance(truth.centre + Vec3(0, truth.radius + 1.5, 0)), 1.5, 0.5);
  EXPECT_NEAR(ls.distance(truth.centre + Vec3(0, 0, truth.radius - 1.5)), -1.5, 0.5);
}

TEST(LevelSet, IntensityIsoSurfaceOfABallField) {
  // value = 100 - distance from a centre: the iso-surface at 80 is a sphere of radius 20.
  Volume v;
  v.geometry.dims = {48, 48, 48};
  v.geometry.spacing = Vec3(1, 1, 1);
  v.values.resize(v.geometry.voxel_count());
  const Vec3 c(23.4, 24.1, 22.8);
  for (int k = 0; k < 48; ++k)
    for (int j = 0; j < 48; ++j)
      for (int i = 0; i < 48; ++i) v.values[v.index(i, j, k)] = float(100 - (Vec3(i, j, k) - c).norm());
  LevelSetOptions raw;
  raw.smoothing = 0;
  const TriangleMesh mesh = mesh_level_set(level_set_from_volume(v, 80.0, raw));
  double worst = 0;
  for (const Vec3& p : mesh.positions) worst = std::max(worst, std::abs((p - c).norm() - 20.0));
  EXPECT_LT(worst, 0.1) << "a smooth field meshes to sub-voxel accuracy";
  EXPECT_TRUE(inspect_topology(mesh).watertight());
}

// The narrow band is a signed distance all across its half-width (3 voxels): the sweep
// from the crossing voxels against the analytic distance to the sphere, at random points on
// shells inside and out, on cubic voxels and on anisotropic, rotated, offset ones (resampled).
TEST(LevelSet, NarrowBandIsTheDistanceAcrossItsWidth) {
  for (const bool anisotropic : {false, true}) {
    SCOPED_TRACE(anisotropic ? "anisotropic, rotated voxels" : "cubic voxels");
    Volume v;
    v.geometry.dims = {56, 56, anisotropic ? 28 : 56};
    v.geometry.spacing = anisotropic ? Vec3(1, 1.25, 2) : Vec3(1, 1, 1);
    v.geometry.origin = anisotropic ? Vec3(-3.3, 2.7, -1.1) : Vec3(0, 0, 0);
    if (anisotropic)
      v.geometry.direction = Eigen::AngleAxisd(0.4, Vec3(1, -2, 1).normalized()).toRotationMatrix();
    v.values.resize(v.geometry.voxel_count());
    const Vec3 c = v.geometry.index_to_world(Vec3(27.3, 27.6, anisotropic ? 13.4 : 27.1));
    const double radius = 17;
    for (int k = 0; k < v.geometry.dims[2]; ++k)
      for (int j = 0; j < 56; ++j)
        for (int i = 0; i < 56; ++i)
          v.values[v.index(i, j, k)] = float(100 - (v.geometry.index_to_world(Vec3(i, j, k)) - c).norm());
    LevelSetOptions raw;
    raw.smoothing = 0;
    const LevelSet ls = level_set_from_volume(v, 100 - radius, raw);
    const double h = ls.voxel_size();
    EXPECT_NEAR(h, 1.0, 1e-12);
    std::mt19937 rng(7);
    std::normal_distribution<double> normal;
    double worst = 0;
    for (int n = 0; n < 2000; ++n) {
      const Vec3 dir = Vec3(normal(rng), normal(rng), normal(rng)).normalized();
      const double d = (n % 11 - 5) * 0.5 * h;  // -2.5 h to 2.5 h
      worst = std::max(worst, std::abs(ls.distance(c + (radius + d) * dir) - d));
    }
    // The crossing is within 0.05 voxel of the sphere; the sweep's first-order scheme adds its
    // error outward (0.14 voxel at 2.5 voxels here). Started from the axis crossings alone, the
    // voxels next to the surface were 0.27 voxel off.
    EXPECT_LT(worst, 0.2 * h) << "the band's distance is off the sphere's";
    EXPECT_NEAR(ls.distance(c), -3 * h, 1e-6) << "the inside is the negative background";
    EXPECT_NEAR(ls.distance(c + Vec3(radius + 8, 0, 0)), 3 * h, 1e-6);
  }
}

// Smoothing restricted to where the sculpt cut: a cube with a ball cut out of it (the removed
// voxels, a staircase). Near the cut one extra pass brings the surface's normals closer to the
// ball's, against the aliasing of thesis Figure 5.6, without moving it off the ball; away from the
// cut only the narrow band's renormalization moves the surface, by a tenth of a voxel (smoothing
// everywhere would round the cube's edges by a voxel and more).
TEST(LevelSet, SmoothingNearTheRemovedRegionOnlyChangesTheCut) {
  const int n = 48;
  const double r = 9.3;
  const Vec3 c(24, 24, 24);  // the ball's centre, inside the cube: a cavity
  Volume mask, removed;
  mask.geometry.dims = removed.geometry.dims = {n, n, n};
  mask.type = removed.type = ScalarType::u8;
  mask.values.assign(mask.geometry.voxel_count(), 0.0f);
  removed.values = mask.values;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const bool cut = (Vec3(i, j, k) - c).norm() <= r;
        removed.values[removed.index(i, j, k)] = cut;
        mask.values[mask.index(i, j, k)] = !cut && std::min({i, j, k}) >= 4 && std::max({i, j, k}) <= 40;
      }
  const LevelSet plain = level_set_from_mask(mask);  // one pass of smoothing everywhere, as always
  LevelSet smoothed = level_set_from_mask(mask);
  smooth_level_set_near(smoothed, removed, 1);
  const TriangleMesh before = mesh_level_set(plain), after = mesh_level_set(smoothed);
  // Inside the dent (well clear of the cube's face, where the ball's surface meets it at an edge).
  // The mean normal error (degrees) and the mean radial offset (voxels) of the cut's vertices.
  auto cut_errors = [&](const TriangleMesh& m) {
    double angle = 0, radial = 0;
    int count = 0;
    for (std::size_t v = 0; v < m.positions.size(); ++v) {
      const Vec3 d = m.positions[v] - c;
      if (std::abs(d.norm() - r) > 1.5) continue;
      angle += std::acos(std::clamp(m.normals[v].dot(-d.normalized()), -1.0, 1.0));
      radial += d.norm() - r;
      ++count;
    }
    EXPECT_GT(count, 200);
    return std::pair{rad_to_deg(angle / count), radial / count};
  };
  const auto [angle_before, radial_before] = cut_errors(before);
  const auto [angle_after, radial_after] = cut_errors(after);
  EXPECT_LT(angle_after, 0.7 * angle_before)
      << "mean normal error in the cut " << angle_before << " -> " << angle_after << " deg";
  EXPECT_LT(std::abs(radial_after - radial_before), 0.5) << "the cut moved " << radial_after - radial_before;
  EXPECT_LT(std::abs(radial_after), 1.0) << "the cut is off the ball by " << radial_after;
  // Far from the cut (more than the reach and the filter's width), the surface is where it was.
  double moved = 0;
  int far = 0;
  for (const Vec3& p : before.positions)
    if ((p - c).norm() > r + 6) moved = std::max(moved, std::abs(smoothed.distance(p))), ++far;
  EXPECT_GT(far, 1000);
  // Only the second filter's renormalization moves it there: 0.12 voxels at most, at the cube's
  // edges, which the constrained smoothing keeps sharper than the Gaussian alone did
  // (docs/volumes.md, "Smoothing is constrained"; 0.03 before it).
  EXPECT_LT(moved, 0.15) << "smoothing leaked away from the cut";
}

// A hollow ball (a shell around an enclosed cavity, as the skull is around the brain) keeps its
// cavity: two surfaces, the inner one facing the centre, the centre outside, the shell's volume.
TEST(LevelSet, EnclosedCavityStaysHollow) {
  const int n = 40;
  const double outer = 15, inner = 9;
  const Vec3 c = Vec3::Constant((n - 1) / 2.0);
  Volume mask;
  mask.geometry.dims = {n, n, n};
  mask.type = ScalarType::u8;
  mask.values.assign(mask.geometry.voxel_count(), 0.0f);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const double d = (Vec3(i, j, k) - c).norm();
        mask.values[mask.index(i, j, k)] = d <= outer && d > inner;
      }
  const LevelSet ls = level_set_from_mask(mask);
  EXPECT_GT(ls.distance(c), 0.0) << "the cavity's centre must be outside";
  EXPECT_NEAR(ls.distance(c + Vec3(0, inner - 1.5, 0)), 1.5, 0.5) << "in the cavity, 1.5 from its wall";
  EXPECT_LT(ls.distance(c + Vec3(12, 0, 0)), 0.0) << "the shell is inside";
  const TriangleMesh mesh = mesh_level_set(ls);
  const MeshTopology topo = inspect_topology(mesh);
  EXPECT_TRUE(topo.watertight());
  EXPECT_EQ(topo.euler_characteristic(), 4) << "two spheres: the outer surface and the cavity's";
  int inner_vertices = 0;
  for (std::size_t v = 0; v < mesh.positions.size(); ++v) {
    const Vec3 d = mesh.positions[v] - c;
    if (d.norm() > (inner + outer) / 2) continue;
    ++inner_vertices;
    EXPECT_GT(mesh.normals[v].dot(-d.normalized()), 0.9) << "the cavity's normals face its centre";
  }
  EXPECT_GT(inner_vertices, 300);
  EXPECT_NEAR(signed_volume(mesh) / (4.0 / 3 * kPi * (std::pow(outer, 3) - std::pow(inner, 3))), 1.0, 0.08);
}

TEST(Mask, VoxelCountsMatchADirectCount) {
  const SampleVolume coax = make_sample("coax", 48);
  const auto& g = coax.labels.geometry;
  Box3 box;
  box.min = Vec3(2.0, 1.0, 3.0);
  box.max = Vec3(9.0, 11.0, 17.5);
  for (const std::vector<int>& labels : {std::vector<int>{1}, {2, 3}, {4}, {1, 2, 3, 4}}) {
    MaskSpec spec;
    spec.labels = labels;
    spec.box = box;
    const Volume mask = make_mask(nullptr, &coax.labels, spec, "coax");
    std::size_t expected = 0, got = 0;
    for (int k = 0; k < g.dims[2]; ++k)
      for (int j = 0; j < g.dims[1]; ++j)
        for (int i = 0; i < g.dims[0]; ++i) {
          const Vec3 p = g.index_to_world(Vec3(i, j, k));
          const int label = int(coax.labels.at(i, j, k));
          const bool inside =
              p.x() >= 2 && p.x() <= 9 && p.y() >= 1 && p.y() <= 11 && p.z() >= 3 && p.z() <= 17.5;
          expected += inside && std::find(labels.begin(), labels.end(), label) != labels.end();
          got += mask.at(i, j, k) != 0;
        }
    EXPECT_EQ(got, expected);
    EXPECT_GT(got, 0u);
  }
  // Voxel-index boxes and intensity ranges, on the vessel's intensities.
  const SampleVolume vessel = make_sample("vessel", 32);
  MaskSpec range;
  range.range = std::make_pair(200.0, 1000.0);
  range.box = Box3{Vec3(2, 3, 4), Vec3(20, 21, 30), true};
  const Volume m = make_mask(&*vessel.intensity, &vessel.labels, range, "vessel");
  std::size_t expected = 0, got = 0;
  const auto& vg = vessel.labels.geometry;
  for (int k = 0; k < vg.dims[2]; ++k)
    for (int j = 0; j < vg.dims[1]; ++j)
      for (int i = 0; i < vg.dims[0]; ++i) {
        const float x = vessel.intensity->at(i, j, k);
        expected += i >= 2 && i <= 20 && j >= 3 && j <= 21 && k >= 4 && k <= 30 && x >= 200 && x <= 1000;
        got += m.at(i, j, k) != 0;
      }
  EXPECT_EQ(got, expected);
}

TEST(Mask, EmptyMaskAndMismatchedGridsAreInputErrors) {
  const SampleVolume coax = make_sample("coax", 32);
  MaskSpec spec;
  spec.labels = {9};
  EXPECT_THROW(make_mask(nullptr, &coax.labels, spec, "coax"), InputError);
  Volume other = coax.labels;
  other.geometry.spacing.x() *= 2;
  spec.labels = {1};
  try {
    make_mask(&other, &coax.labels, spec, "scene.json");
    FAIL() << "mismatched grids accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "label_file");
  }
}

TEST(Vdb, LevelSetAndVolumeRoundTrip) {
  const SampleVolume lshape = make_sample("lshape", 32);
  MaskSpec spec;
  spec.labels = {1};
  const LevelSet ls = level_set_from_mask(make_mask(nullptr, &lshape.labels, spec, "lshape"));
  const fs::path path = scratch("lshape.vdb");
  write_file_atomically(path, encode_vdb({&ls}));
  const LevelSet back = read_vdb_level_set(path);
  EXPECT_EQ(back.active_voxels(), ls.active_voxels());
  EXPECT_EQ(back.voxel_size(), ls.voxel_size());
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-2, 34);
  for (int n = 0; n < 200; ++n) {
    const Vec3 p(u(rng), u(rng), u(rng) / 2);
    EXPECT_EQ(back.distance(p), ls.distance(p));
  }
  // A volume (with its placement) through .vdb.
  Volume v = make_sample("sphere", 24).labels;
  const Volume read = read_volume(write_volume(v, "sphere.vdb"));
  expect_same_geometry(read.geometry, v.geometry, 1e-6);
  EXPECT_EQ(read.values, v.values);
}

TEST(Pyramid, VoxelCoordinatesMapBetweenLevels) {
  Volume v = make_sample("sphere", 32).labels;
  const auto pyramid = make_pyramid(v, 3, Reduce::mean);
  ASSERT_EQ(pyramid.size(), 3u);
  EXPECT_EQ(pyramid[1].geometry.dims, (std::array<int, 3>{16, 13, 8}));
  EXPECT_EQ(pyramid[2].geometry.spacing, 4 * v.geometry.spacing);
  // The same continuous index, expressed at either level, is the same world point.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(0, 6);
  for (int n = 0; n < 50; ++n) {
    const Vec3 at2(u(rng), u(rng), u(rng));
    const Vec3 at0 = pyramid_index(at2, 2, 0);
    EXPECT_LT((pyramid[2].geometry.index_to_world(at2) - v.geometry.index_to_world(at0)).norm(), 1e-9);
    EXPECT_LT((pyramid_index(at0, 0, 2) - at2).norm(), 1e-12);
  }
  // Voxel j of level 1 is the mean of voxels 2j, 2j+1 of level 0 (brute force).
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 13; ++j)
      for (int i = 0; i < 16; ++i) {
        double sum = 0;
        int n = 0;
        for (int dz = 0; dz < 2; ++dz)
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx)
              if (2 * j + dy < v.geometry.dims[1]) sum += v.at(2 * i + dx, 2 * j + dy, 2 * k + dz), ++n;
        ASSERT_NEAR(pyramid[1].at(i, j, k), sum / n, 1e-6);
      }
  // Majority keeps labels integral; ties go to the smaller label.
  Volume labels;
  labels.geometry.dims = {2, 2, 2};
  labels.values = {3, 3, 5, 5, 5, 3, 5, 3};
  EXPECT_EQ(halve(labels, Reduce::majority).values, std::vector<float>{3});
  labels.values = {1, 2, 2, 2, 7, 7, 7, 2};
  EXPECT_EQ(halve(labels, Reduce::majority).values, std::vector<float>{2});
}

TEST(Pyramid, CoarserLevelsMeshTheSameShape) {
  SurfaceSpec spec;
  const fs::path labels = write_volume(make_sample("sphere").labels, "sphere_levels.nrrd");
  spec.volume = labels;
  spec.labels = {"1"};
  const SphereTruth truth = sphere_truth(make_sample("sphere"));
  for (int level = 0; level < 3; ++level) {
    spec.level = level;
    const Surface s = extract_surface(spec, "test", "structure.");
    double worst = 0;
    for (const Vec3& p : s.mesh.positions)
      worst = std::max(worst, std::abs((p - truth.centre).norm() - truth.radius));
    EXPECT_LT(worst, 1.6 * std::pow(2, level)) << "level " << level;
    EXPECT_NEAR(s.level_set.voxel_size(), 0.8 * std::pow(2, level), 1e-12);
  }
}

}  // namespace
}  // namespace serpentine
