// SPDX-License-Identifier: GPL-3.0-or-later
// The sweep map and both deformations against analytic truths: a straight structure on a straight
// curve (the identity, a rigid motion, an affine stretch with the predicted length and volume), a
// bent curve where the grid and vertex results must agree, round trips of the map, a roll, folds
// on curves built to fold, and UVs carried through.
#include <gtest/gtest.h>
#include <algorithm>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <random>

#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/nurbs.h"
#include "serpentine/deform/cross_section.h"
#include "serpentine/deform/deform.h"
#include "serpentine/exporters/mesh_read.h"
#include "serpentine/exporters/png.h"
#include "serpentine/volume/level_set.h"

namespace serpentine {
namespace {

namespace fs = std::filesystem;

// A PNG file's cross-section, as the pipeline reads one.
CrossSection read_png_cross_section(const fs::path& path, double pixel_size) {
  return cross_section_from_image(decode_png(read_file(path), path.string()), pixel_size, path.string());
}

NurbsCurve straight(const Vec3& a, const Vec3& b) {
  return clamped_bspline({a, (2 * a + b) / 3, (a + 2 * b) / 3, b});
}

// A capsule of radius r (world units) around the segment a–b, as a 0/1 mask on a unit grid, and
// its level set and mesh.
struct Structure {
  LevelSet level_set;
  TriangleMesh mesh;
};

Structure capsule(const Vec3& a, const Vec3& b, double r, const std::array<int, 3>& dims) {
  Volume v;
  v.geometry.dims = dims;
  v.type = ScalarType::u8;
  v.values.assign(v.geometry.voxel_count(), 0.0f);
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const Vec3 p(i, j, k), d = b - a;
        const double t = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
        v.values[v.index(i, j, k)] = (p - a - t * d).norm() <= r ? 1.0f : 0.0f;
      }
  Structure s;
  LevelSetOptions o;
  o.smoothing = 1;
  s.level_set = level_set_from_mask(v, o);
  s.mesh = mesh_level_set(s.level_set);
  return s;
}

SweepMap make_map(const NurbsCurve& source, const NurbsCurve& target, SweepOptions options = {}) {
  const SweepCurve src(source, 0.25, Vec3(0, 0, 1));
  const SweepCurve tgt(target, 0.25, src.frames().front().normal);
  return SweepMap(src, tgt, std::move(options));
}

struct Deformed {
  LevelSet grid;
  TriangleMesh grid_mesh, vertex_mesh;
};

Deformed deform_both(const Structure& s, const SweepMap& map) {
  Deformed d;
  const RadialProfile profile = radial_profile(map, s.mesh.positions, 1.0);
  d.grid = deform_level_set(s.level_set, map, grid_options_for(map, profile, s.level_set.voxel_size()));
  d.grid_mesh = mesh_level_set(d.grid);
  d.vertex_mesh = deform_vertices(s.mesh, map);
  return d;
}

TEST(SweepCurve, LocalAndWorldAreInverseOnABentCurve) {
  const NurbsCurve c = clamped_bspline({{0, 0, 0}, {20, 0, 0}, {20, 20, 5}, {0, 20, 10}, {0, 0, 20}});
  const SweepCurve sc(c, 0.25, Vec3(0, 0, 1));
  for (const Vec3& p : {Vec3(10, 2, 1), Vec3(18, 10, 3), Vec3(-3, 1, 0), Vec3(2, 18, 9), Vec3(1, 1, 24)}) {
    const Vec3 l = sc.local(p);
    EXPECT_LT((sc.world(l) - p).norm(), 1e-6) << p.transpose();
    // The nearest point: its offset is orthogonal to the tangent (within the sampling).
    if (l.x() > 0 && l.x() < sc.length()) {
      EXPECT_LT(std::abs((p - sc.at(l.x()).origin).dot(sc.at(l.x()).tangent)), 1e-3);
    }
  }
  // Past the start: the straight extension.
  const Frame f0 = sc.at(0);
  const Vec3 behind = f0.origin - 3 * f0.tangent + 0.5 * f0.normal;
  EXPECT_NEAR(sc.local(behind).x(), -3, 1e-9);
}

TEST(SweepCurve, LocalFindsTheNearestPointAgainstEverySample) {
  // A helix-like curve that comes back near itself (turns 3 apart, radius 10), queried within 2.5
  // of it (between its turns too, and on the sides of cells), with cells of several sizes (the
  // per-cell candidate lists, and the ring search behind them): the nearest point found is never
  // farther than the nearest of all the samples, by brute force. (Near a bend tighter than the
  // query's distance the Newton steps from the right sample can stop at a worse foot point; the
  // curve stage keeps bends wider than the structure.)
  std::vector<Vec3> turns;
  for (int n = 0; n <= 40; ++n)
    turns.emplace_back(10 * std::cos(n * kPi / 6), 10 * std::sin(n * kPi / 6), 3.0 * n / 12);
  const NurbsCurve c = clamped_bspline(turns);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (double cell : {0.0, 1.0, 2.0, 8.0}) {
    const SweepCurve sc(c, 0.25, Vec3(0, 0, 1), cell);
    for (int n = 0; n < 4000; ++n) {
      const Frame& f = sc.frames()[rng() % sc.frames().size()];
      Vec3 p = f.origin + 2.5 * std::abs(u(rng)) * Vec3(u(rng), u(rng), u(rng)).normalized();
      if (n % 3 == 0) p = (p * 2).array().round() / 2;  // on the sides of cells 1, 2 and 8 wide
      double nearest = std::numeric_limits<double>::infinity();
      for (const Frame& g : sc.frames()) nearest = std::min(nearest, (g.origin - p).norm());
      const Vec3 l = sc.local(p);
      const double found = (sc.world(Vec3(l.x(), 0, 0)) - p).norm();
      ASSERT_LE(found, nearest + 1e-3) << "cell " << cell << ", point " << p.transpose();
    }
  }
}

// Straight stretches, gentle bends, a hairpin (radius about 3) and a return near itself.
NurbsCurve hairpin_curve() {
  return clamped_bspline({{0, 0, 0},
                          {30, 0, 0},
                          {60, 0, 0},
                          {70, 20, 0},
                          {60, 40, 5},
                          {20, 40, 5},
                          {10, 30, 5},
                          {20, 8, 6},
                          {50, 10, 6},
                          {56, 10, 6},
                          {58, 13, 6},
                          {56, 16, 6},
                          {40, 16, 6}});
}

TEST(SweepCurve, ANeighbourhoodsDescentFindsWhatTheFullSearchFinds) {
  // Leaves of eight voxels along a curve with straight stretches, gentle bends, a hairpin tighter
  // than the reach (where the squared distance along the curve has two minima) and a return near
  // itself: for every voxel within reach, local() through the leaf's neighbourhood
  // (the descent where it is certified convex) against local() over the same candidates (the
  // coarse and full search) and against the nearest of all samples by brute force. Both kinds of
  // neighbourhood must occur, or the test tests nothing.
  const NurbsCurve c = hairpin_curve();
  const SweepCurve sc(c, 0.25, Vec3(0, 0, 1));
  const double h = 0.7, reach = 6, half_diagonal = 3.5 * std::sqrt(3.0) * h;
  std::size_t convex = 0, other = 0, queries = 0;
  Vec3 lo = Vec3::Constant(1e9), hi = -lo;
  for (const Frame& f : sc.frames()) lo = lo.cwiseMin(f.origin), hi = hi.cwiseMax(f.origin);
  const Eigen::Array3i first = (lo / (8 * h)).array().floor().cast<int>(),
                       last = (hi / (8 * h)).array().floor().cast<int>();
  for (int lz = first.z(); lz <= last.z(); ++lz)
    for (int ly = first.y(); ly <= last.y(); ++ly)
      for (int lx = first.x(); lx <= last.x(); ++lx) {
        const Vec3 corner = 8 * h * Vec3(lx, ly, lz);
        const Vec3 centre = corner + Vec3::Constant(3.5 * h);
        SweepCurve::Neighbourhood near = sc.neighbourhood(centre, reach + half_diagonal, half_diagonal);
        ++(near.convex ? convex : other);
        for (int k = 0; k < 512; ++k) {
          const Vec3 p = corner + h * Vec3(k >> 6, (k >> 3) & 7, k & 7);
          const std::optional<Vec3> a = sc.local(p, near, reach), b = sc.local(p, near.candidates, reach);
          double nearest = std::numeric_limits<double>::infinity();
          for (const Frame& g : sc.frames()) nearest = std::min(nearest, (g.origin - p).norm());
          ASSERT_EQ(a.has_value(), nearest <= reach) << p.transpose();
          ASSERT_EQ(a.has_value(), b.has_value()) << p.transpose();
          if (!a) continue;
          ++queries;
          ASSERT_EQ(*a, *b) << p.transpose();
        }
      }
  EXPECT_GT(convex, 20u);
  EXPECT_GT(other, 20u);
  EXPECT_GT(queries, 40000u);
}

TEST(SweepCurve, QueriesInOrderAlongASurfaceFindWhatTheFullSearchFinds) {
  // Rings of points around the neighbourhood test's curve (its hairpin tighter than the rings'
  // radius), queried in order as a tube's vertices are: local(), whose nearest sample goes downhill
  // from the last query's where the cell is certified convex, against the full search over every
  // sample. The same bytes (random radii: no ties between two samples).
  const NurbsCurve c = hairpin_curve();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> radius(0.2, 4.5), angle(0, 2 * kPi);
  for (double cell : {0.0, 2.0, 8.0}) {
    const SweepCurve sc(c, 0.25, Vec3(0, 0, 1), cell);
    std::vector<int> all(sc.frames().size());
    std::iota(all.begin(), all.end(), 0);
    const double inf = std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < sc.frames().size(); i += 2)
      for (int k = 0; k < 24; ++k) {
        const Frame& f = sc.frames()[i];
        const double r = radius(rng), t = angle(rng);
        const Vec3 p = f.origin + r * (std::cos(t) * f.normal + std::sin(t) * f.binormal);
        ASSERT_EQ(sc.local(p), *sc.local(p, all, inf)) << "cell " << cell << ", point " << p.transpose();
      }
  }
}

TEST(SweepMap, ForwardThenInverseIsTheIdentity) {
  const NurbsCurve src = clamped_bspline({{0, 0, 0}, {10, 3, 0}, {20, 0, 2}, {30, -2, 4}});
  const NurbsCurve tgt = clamped_bspline({{5, 5, 5}, {30, 5, 5}, {30, 40, 10}, {0, 40, 20}, {0, 0, 30}});
  SweepOptions o;
  o.preserve_volume = true;
  o.roll_deg = 40;
  const SweepMap map = make_map(src, tgt, o);
  for (const Vec3& p : {Vec3(3, 1, 1), Vec3(15, 3, -1), Vec3(28, -1, 5), Vec3(10, 2.5, 1.5)})
    EXPECT_LT((map.inverse(map.forward(p)) - p).norm(), 1e-5) << p.transpose();
}

TEST(SweepDeform, StraightOnTheSameStraightCurveDeformsToItself) {
  const Vec3 a(8, 12, 12), b(40, 12, 12);
  const Structure s = capsule(a, b, 5, {48, 24, 24});
  const SweepMap map = make_map(straight(a, b), straight(a, b));
  const Deformed d = deform_both(s, map);
  const SurfaceDistance grid = compare_surfaces(s.level_set, s.mesh, d.grid_mesh, 1.0);
  const SurfaceDistance vertex = compare_surfaces(s.level_set, s.mesh, d.vertex_mesh, 1.0);
  EXPECT_LT(grid.hausdorff, 0.5);
  EXPECT_LT(vertex.hausdorff, 0.5);
  EXPECT_LT(grid.mean, 0.1);
}

TEST(SweepDeform, AStraightCurveElsewhereMovesItRigidly) {
  const Vec3 a(8, 12, 12), b(40, 12, 12);
  const Structure s = capsule(a, b, 5, {48, 24, 24});
  // The same length, from another start, along another direction; frames start from the source's
  // normal carried by the rotation that takes one tangent to the other.
  const Vec3 dir = Vec3(1, 2, 2).normalized(), start(60, -10, 30);
  const SweepCurve src(straight(a, b), 0.25, Vec3(0, 0, 1));
  const Eigen::Quaterniond rot = Eigen::Quaterniond::FromTwoVectors(Vec3::UnitX(), dir);
  const SweepCurve tgt(straight(start, start + (b - a).norm() * dir), 0.25, rot * src.frames()[0].normal);
  const SweepMap map(src, tgt, {});
  const Deformed d = deform_both(s, map);
  TriangleMesh expected = s.mesh;
  for (Vec3& p : expected.positions) p = start + rot * (p - a);
  const LevelSet expected_set = level_set_from_mesh(expected, 0.5, "expected");
  EXPECT_LT(compare_surfaces(expected_set, expected, d.grid_mesh, 0.5).hausdorff, 0.5);
  EXPECT_LT(compare_surfaces(expected_set, expected, d.vertex_mesh, 0.5).hausdorff, 0.5);
}

TEST(SweepDeform, StretchGivesThePredictedLengthAndVolume) {
  const Vec3 a(8, 12, 12), b(32, 12, 12);
  const Structure s = capsule(a, b, 5, {40, 24, 24});
  const double v0 = signed_volume(s.mesh);
  const auto [lo0, hi0] = bounds(s.mesh);
  // The grid method's own volume at no stretch: resampling shrinks a convex surface slightly.
  const double v0_grid = signed_volume(deform_both(s, make_map(straight(a, b), straight(a, b))).grid_mesh);
  EXPECT_NEAR(v0_grid / v0, 1, 0.03);
  for (const bool keep : {false, true}) {
    SweepOptions o;
    o.preserve_volume = keep;
    // Twice as long: the map is affine on a straight line, so the predictions are exact.
    const Vec3 c(10, 40, 12);
    const SweepMap map = make_map(straight(a, b), straight(c, c + Vec3(2 * (b - a).norm(), 0, 0)), o);
    EXPECT_NEAR(map.stretch(), 2, 1e-9);
    const Deformed d = deform_both(s, map);
    for (const TriangleMesh* m : {&d.grid_mesh, &d.vertex_mesh}) {
      const auto [lo, hi] = bounds(*m);
      EXPECT_NEAR((hi.x() - lo.x()) / (hi0.x() - lo0.x()), 2, 0.04) << "preserve_volume " << keep;
      // The vertex map is affine here, so exact; the grid's shrink grows as the cross-section thins
      // (the volume-keeping radius is 3.5 voxels): 4% at most.
      const bool grid = m == &d.grid_mesh;
      EXPECT_NEAR(signed_volume(*m) / (grid ? v0_grid : v0), keep ? 1.0 : 2.0, grid ? 0.04 : 0.005)
          << "preserve_volume " << keep;
      EXPECT_NEAR((hi.y() - lo.y()) / (hi0.y() - lo0.y()), keep ? 1 / std::sqrt(2.0) : 1.0, 0.05);
    }
  }
}

// A capsule of radius 4 along x and its map onto a bent curve: the bent case of the tests below.
const Vec3 kBentFrom(8, 12, 12), kBentTo(40, 12, 12);
Structure bent_capsule() { return capsule(kBentFrom, kBentTo, 4, {48, 24, 24}); }
SweepMap bent_map() {
  return make_map(straight(kBentFrom, kBentTo),
                  clamped_bspline({{10, 10, 10}, {40, 10, 10}, {50, 40, 20}, {20, 50, 30}, {10, 30, 40}}));
}

TEST(SweepDeform, GridAndVertexAgreeWithinAVoxelOnABentCurve) {
  const Structure s = bent_capsule();
  const SweepMap map = bent_map();
  const Deformed d = deform_both(s, map);
  const SurfaceDistance agree = compare_surfaces(d.grid, d.grid_mesh, d.vertex_mesh, 0.5);
  EXPECT_LT(agree.hausdorff, 1.0);
  EXPECT_LT(agree.mean, 0.2);
  // Both closed; the volume grows with the stretch (cross-section kept).
  EXPECT_TRUE(inspect_topology(d.grid_mesh, 1e-6).watertight());
  EXPECT_NEAR(signed_volume(d.grid_mesh) / signed_volume(s.mesh), map.stretch(), 0.08 * map.stretch());
}

// The deformed grid is a signed distance, not only a surface: a voxel and two on either side of
// the vertex-deformed surface (along its normals) it reads the distance to that surface that
// OpenVDB's mesh-to-volume measures (the closest triangle's).
TEST(SweepDeform, TheDeformedGridIsADistanceAcrossItsBand) {
  const Structure s = bent_capsule();
  const SweepMap map = bent_map();
  Deformed d = deform_both(s, map);
  compute_vertex_normals(d.vertex_mesh);
  const double h = d.grid.voxel_size();
  const LevelSet truth = level_set_from_mesh(d.vertex_mesh, h, "vertex-deformed", 5);
  for (const double t : {-2.0, -1.0, 1.0, 2.0}) {
    double worst = 0, sum = 0;
    for (std::size_t v = 0; v < d.vertex_mesh.positions.size(); ++v) {
      const Vec3 q = d.vertex_mesh.positions[v] + t * h * d.vertex_mesh.normals[v];
      const double e = std::abs(d.grid.distance(q) - truth.distance(q));
      worst = std::max(worst, e), sum += e;
    }
    const double mean = sum / double(d.vertex_mesh.positions.size());
    EXPECT_LT(mean, 0.15 * h) << "at " << t << " voxels";
    EXPECT_LT(worst, 0.8 * h) << "at " << t << " voxels";
    std::printf("at %+.0f voxels: mean %.3f, worst %.3f voxels\n", t, mean / h, worst / h);
  }
}

// Where the visited voxels cover the band (grid_options_for's margins), the band swept in place is
// the band dilated from the crossings: the same active voxels, the same distance everywhere around,
// bit for bit; with a cut face too.
void expect_in_place_is_dilated(const Structure& s, const SweepMap& map) {
  const RadialProfile profile = radial_profile(map, s.mesh.positions, 1.0);
  GridDeformOptions in_place = grid_options_for(map, profile, 1.0);
  ASSERT_TRUE(in_place.covers_band);
  for (const bool cut : {false, true}) {
    if (cut) in_place.clip = std::pair{-1e30, 0.5 * map.target().length()};
    GridDeformOptions dilated = in_place;
    dilated.covers_band = false;
    const LevelSet a = deform_level_set(s.level_set, map, in_place),
                   b = deform_level_set(s.level_set, map, dilated);
    ASSERT_GT(a.active_voxels(), 1000u);
    EXPECT_EQ(a.active_voxels(), b.active_voxels());
    const TriangleMesh m = mesh_level_set(b);
    const auto [lo, hi] = bounds(m);
    std::size_t differ = 0, asked = 0;
    for (double z = std::floor(lo.z()) - 5; z <= hi.z() + 5; ++z)
      for (double y = std::floor(lo.y()) - 5; y <= hi.y() + 5; ++y)
        for (double x = std::floor(lo.x()) - 5; x <= hi.x() + 5; ++x, ++asked)
          differ += a.distance(Vec3(x, y, z)) != b.distance(Vec3(x, y, z));
    EXPECT_EQ(differ, 0u) << "of " << asked << (cut ? ", cut" : "");
  }
}

TEST(SweepDeform, TheBandSweptInPlaceIsTheDilatedBand) {
  expect_in_place_is_dilated(bent_capsule(), bent_map());
  // A flat-ended cylinder whose end lands in a bend of under twice its radius: on the bend's
  // inside a margin along the curve is a third as much in space, so the margin past the end is
  // widened.
  Volume v;
  v.geometry.dims = {40, 16, 16};
  v.type = ScalarType::u8;
  v.values.assign(v.geometry.voxel_count(), 0.0f);
  for (int k = 0; k < 16; ++k)
    for (int j = 0; j < 16; ++j)
      for (int i = 4; i <= 35; ++i)
        v.values[v.index(i, j, k)] = std::hypot(j - 8.0, k - 8.0) <= 4 ? 1.0f : 0.0f;
  Structure flat;
  flat.level_set = level_set_from_mask(v);
  flat.mesh = mesh_level_set(flat.level_set);
  std::vector<Vec3> turn{{0, 0, 0}, {20, 0, 0}};
  for (int i = 0; i <= 12; ++i)
    turn.emplace_back(30 + 5.5 * std::sin(kPi * i / 12), 5.5 - 5.5 * std::cos(kPi * i / 12), 0);
  SweepOptions o;  // the end a third of the way round the turn, not past the curve's end
  o.target_s1 = SweepCurve(clamped_bspline(turn), 0.25, Vec3(0, 0, 1)).length() - 0.6 * kPi * 5.5;
  expect_in_place_is_dilated(flat, make_map(straight({4, 8, 8}, {35, 8, 8}), clamped_bspline(turn), o));
}

// Two sections cut where they meet: each closed, and together exactly the uncut structure (no
// gap, no overlap at the seam).
TEST(SweepDeform, SectionsMeetWithoutAGap) {
  const Vec3 a(8, 12, 12), b(40, 12, 12);
  const Structure s = capsule(a, b, 5, {48, 24, 24});
  const NurbsCurve tgt = clamped_bspline({{10, 10, 10}, {40, 10, 10}, {50, 40, 20}, {20, 50, 30}});
  const SweepMap map = make_map(straight(a, b), tgt);
  const RadialProfile profile = radial_profile(map, s.mesh.positions, 1.0);
  const GridDeformOptions all = grid_options_for(map, profile, 1.0);
  const double whole = signed_volume(mesh_level_set(deform_level_set(s.level_set, map, all)));
  const double seam = 0.5 * map.target().length();
  double parts = 0;
  for (const auto& clip : {std::pair{-1e30, seam}, std::pair{seam, 1e30}}) {
    GridDeformOptions o = all;
    o.clip = clip;
    const TriangleMesh m = mesh_level_set(deform_level_set(s.level_set, map, o));
    EXPECT_TRUE(inspect_topology(m, 1e-6).watertight());
    parts += signed_volume(m);
  }
  EXPECT_NEAR(parts / whole, 1, 0.01);
}

TEST(SweepMap, RollTurnsTheCrossSection) {
  const NurbsCurve line = straight({0, 0, 0}, {10, 0, 0});
  SweepOptions o;
  o.roll_deg = 90;
  const SweepMap map = make_map(line, line, o);
  const Frame f = map.source().at(10);
  // At the end the normal direction has turned onto the binormal.
  const Vec3 q = map.forward(f.origin + 2 * f.normal);
  EXPECT_LT((q - (f.origin + 2 * f.binormal)).norm(), 1e-6);
  // Halfway, by 45 degrees.
  const Frame h = map.source().at(5);
  const Vec3 qh = map.forward(h.origin + 2 * h.normal);
  EXPECT_NEAR((qh - h.origin).normalized().dot(h.normal), std::cos(kPi / 4), 1e-6);
}

TEST(FoldOver, ATightBendFoldsAndAGentleOneDoesNot) {
  const NurbsCurve src = straight({0, 0, 0}, {40, 0, 0});
  // A hairpin: the curve turns 180 degrees within a few units.
  const NurbsCurve hairpin = clamped_bspline({{0, 0, 0}, {20, 0, 0}, {24, 3, 0}, {20, 6, 0}, {0, 6, 0}});
  const SweepMap tight = make_map(src, hairpin);
  const auto folds = find_fold_overs(tight, [](double) { return 5.0; });
  ASSERT_FALSE(folds.empty());
  bool curvature = false, overlap = false;
  for (const FoldOver& f : folds) {
    curvature |= f.kind == FoldKind::curvature;
    overlap |= f.kind == FoldKind::overlap;
    EXPECT_GT(f.ratio, 1);
    EXPECT_FALSE(f.remedy.empty());
  }
  EXPECT_TRUE(curvature);
  EXPECT_TRUE(overlap);  // the two legs are 6 apart, the structure 10 across
  // The worst curvature lies at the bend, about half way along.
  for (const FoldOver& f : folds)
    if (f.kind == FoldKind::curvature) {
      EXPECT_NEAR(f.s / tight.target().length(), 0.5, 0.15);
    }
  const NurbsCurve gentle = clamped_bspline({{0, 0, 0}, {20, 0, 0}, {60, 30, 0}, {20, 60, 0}, {0, 60, 0}});
  EXPECT_TRUE(find_fold_overs(make_map(src, gentle), [](double) { return 5.0; }).empty());
}

// A box of 12 triangles, half-width w, from z = 0 to z = len, seamed like a textured asset: each
// face its own four vertices with UVs.
TriangleMesh seamed_box(double w, double len) {
  TriangleMesh m;
  const Vec3 lo(-w, -w, 0), hi(w, w, len);
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      const int base = int(m.positions.size());
      for (int k = 0; k < 4; ++k) {
        Vec3 p;
        p[axis] = side ? hi[axis] : lo[axis];
        p[u] = (k == 1 || k == 2) ? hi[u] : lo[u];
        p[v] = k >= 2 ? hi[v] : lo[v];
        m.positions.push_back(p);
        m.uvs.emplace_back(k == 1 || k == 2, k >= 2);
      }
      if (side)
        m.triangles.push_back({base, base + 1, base + 2}), m.triangles.push_back({base, base + 2, base + 3});
      else
        m.triangles.push_back({base, base + 2, base + 1}), m.triangles.push_back({base, base + 3, base + 2});
    }
  compute_vertex_normals(m);
  return m;
}

// The truth for a bent coarse mesh: the swept surface is the map of the flat faces, so the midpoint
// of every deformed edge must lie near the map of the source edge's midpoint. The 12-triangle box
// cuts straight across the bend; split along the skeleton, it follows it within the chord's sagitta.
TEST(MeshDeform, ACoarseBoxSplitAlongItsSkeletonBendsOntoTheSweptSurface) {
  const NurbsCurve axis = straight({0, 0, 0}, {0, 0, 40});
  std::vector<Vec3> arc;
  for (int i = 0; i <= 16; ++i) {
    const double a = M_PI * i / 16;
    arc.emplace_back(30 * std::sin(a), 0, 30 - 30 * std::cos(a));  // a half circle of radius 30
  }
  const SweepMap map = make_map(axis, clamped_bspline(arc));
  auto worst_midpoint_gap = [&](const TriangleMesh& m) {
    const TriangleMesh d = deform_vertices(m, map);
    double worst = 0;
    for (const auto& t : m.triangles)
      for (int k = 0; k < 3; ++k) {
        const auto a = std::size_t(t[std::size_t(k)]), b = std::size_t(t[std::size_t((k + 1) % 3)]);
        const Vec3 mid = 0.5 * (d.positions[a] + d.positions[b]);
        worst = std::max(worst, (mid - map.forward(0.5 * (m.positions[a] + m.positions[b]))).norm());
      }
    return worst;
  };
  TriangleMesh box = seamed_box(3, 40);
  EXPECT_GT(worst_midpoint_gap(box), 10.0);  // sheared: the long edges cut across the half circle
  const SweepCurve& src = map.source();
  const double max_edge = 0.2 * 30 / map.stretch();
  std::vector<Slice> made;
  std::vector<double> along;
  for (const Vec3& p : box.positions) along.push_back(src.local(p).x());
  ASSERT_TRUE(slice_along(box, along, max_edge, 100000, &made));
  ASSERT_EQ(along.size(), box.positions.size());
  // A chord of arc length c = 6 on a bend of radius about 30 is off the arc by c^2 / (8 R) = 0.15.
  EXPECT_LT(worst_midpoint_gap(box), 0.5);
  // Only what must bend was cut: the 4 long faces' 8 triangles into ceil(40 / max_edge) bands
  // each (a band is a triangle, a quad or a pentagon: at most 3 triangles), the 2 ends whole.
  const auto bands = std::size_t(std::ceil(40 / max_edge));
  EXPECT_LE(box.triangles.size(), 8 * bands * 3 + 4);
  EXPECT_GE(box.triangles.size(), 8 * bands + 4);
  EXPECT_EQ(made.size(), box.positions.size() - seamed_box(3, 40).positions.size());
  // The seams stay closed: welded, the box is still a closed surface.
  EXPECT_TRUE(inspect_topology(deform_vertices(box, map), 1e-9).watertight());
}

TEST(MeshDeform, AStraightSeamedMeshOnItsOwnAxisIsUnchanged) {
  const TriangleMesh box = seamed_box(2, 30);
  const NurbsCurve axis = straight({0, 0, 0}, {0, 0, 30});
  const TriangleMesh d = deform_vertices(box, make_map(axis, axis));
  ASSERT_EQ(d.positions.size(), box.positions.size());
  for (std::size_t v = 0; v < box.positions.size(); ++v) {
    EXPECT_LT((d.positions[v] - box.positions[v]).norm(), 1e-6);
    EXPECT_LT((d.normals[v] - box.normals[v]).norm(), 1e-6);  // hard edges stay hard
  }
  EXPECT_EQ(d.uvs, box.uvs);
  EXPECT_EQ(d.triangles, box.triangles);
}

// A cylinder seamed as a textured one is (its first column of vertices repeated at the end with
// u = 1, and a second copy of a few vertices with a normal of its own, a hard edge), bent onto an
// arc. The truth for the seam is the welded cylinder bent the same way: each copy's normal is the
// welded vertex's; the hard-edged copies keep their own faces' normal.
TEST(MeshDeform, SeamCopiesShareTheWeldedNormalAndHardEdgesStayHard) {
  constexpr int around = 24, along = 30;
  TriangleMesh seamed, plain;
  for (int j = 0; j < along; ++j)
    for (int i = 0; i <= around; ++i) {
      const double t = 2 * M_PI * i / around;
      const Vec3 p(3 * std::cos(t), 3 * std::sin(t), 40.0 * j / (along - 1));
      seamed.positions.push_back(i == around ? Vec3(3, 0, p.z()) : p);  // the seam: bit-equal copies
      seamed.uvs.emplace_back(double(i) / around, double(j) / (along - 1));
      if (i < around) plain.positions.push_back(p);
    }
  for (int j = 0; j + 1 < along; ++j)
    for (int i = 0; i < around; ++i) {
      const int a = j * (around + 1) + i, b = a + 1;
      seamed.triangles.push_back({a, b, b + around + 1}),
          seamed.triangles.push_back({a, b + around + 1, a + around + 1});
      const int pa = j * around + i, pb = j * around + (i + 1) % around;
      plain.triangles.push_back({pa, pb, pb + around}),
          plain.triangles.push_back({pa, pb + around, pa + around});
    }
  compute_vertex_normals(seamed);
  for (int j = 0; j < along; ++j)  // the seam's copies: one normal across the seam
    seamed.normals[std::size_t(j * (around + 1) + around)] = seamed.normals[std::size_t(j * (around + 1))];
  // A hard-edged flap: a triangle on three of the cylinder's positions, its own vertices and normal.
  const int base = int(seamed.positions.size());
  for (int v : {5, 6, 5 + around + 1}) {
    seamed.positions.push_back(seamed.positions[std::size_t(v)]);
    seamed.uvs.emplace_back(0, 0);
  }
  seamed.triangles.push_back({base, base + 2, base + 1});  // facing in: its normal far from the wall's
  seamed.normals.resize(seamed.positions.size());
  const Vec3 inward = -Vec3(std::cos(2 * M_PI * 5.5 / around), std::sin(2 * M_PI * 5.5 / around), 0);
  for (int k = 0; k < 3; ++k) seamed.normals[std::size_t(base + k)] = inward;
  std::vector<Vec3> arc;
  for (int i = 0; i <= 16; ++i) {
    const double a = 0.5 * M_PI * i / 16;
    arc.emplace_back(40 * std::sin(a), 0, 40 - 40 * std::cos(a));
  }
  const SweepMap map = make_map(straight({0, 0, 0}, {0, 0, 40}), clamped_bspline(arc));
  const TriangleMesh d = deform_vertices(seamed, map);
  TriangleMesh truth = deform_vertices(plain, map);
  compute_vertex_normals(truth);
  const std::vector<int> id = weld_by_position(seamed);
  double worst = 0;
  for (int j = 0; j < along; ++j)
    for (int i = 0; i <= around; ++i) {
      const auto v = std::size_t(j * (around + 1) + i), w = std::size_t(j * around + i % around);
      worst = std::max(worst, (d.normals[v] - truth.normals[w]).norm());
      EXPECT_EQ(id[v], id[std::size_t(j * (around + 1) + i % around)]);
    }
  EXPECT_LT(worst, 1e-9);
  const Vec3 flap = (d.positions[std::size_t(base + 2)] - d.positions[std::size_t(base)])
                        .cross(d.positions[std::size_t(base + 1)] - d.positions[std::size_t(base)])
                        .normalized();
  for (int k = 0; k < 3; ++k) EXPECT_LT((d.normals[std::size_t(base + k)] - flap).norm(), 1e-9);
  EXPECT_LT(d.normals[5].dot(flap), 0);  // the wall's normal is not the flap's
}

TEST(MeshDeform, ARigidPartKeepsItsShapeAndTheBentOneDoesNot) {
  TriangleMesh two = seamed_box(2, 30);
  TriangleMesh side = seamed_box(1, 4);
  for (Vec3& p : side.positions) p += Vec3(10, 0, 12);
  two.append(side);
  const auto [component, count] = connected_components(two);
  ASSERT_EQ(count, 2);
  EXPECT_EQ(component.front(), 0);  // the larger box
  std::vector<Anchor> rigid(two.positions.size());
  for (std::size_t v = 0; v < rigid.size(); ++v)
    if (component[v] == 1) rigid[v].s = 14;
  const std::vector<Vec3> arc{{0, 0, 0}, {0, 0, 10}, {10, 0, 20}, {25, 0, 22}};
  const SweepMap map = make_map(straight({0, 0, 0}, {0, 0, 30}), clamped_bspline(arc));
  const TriangleMesh d = deform_vertices(two, map, rigid);
  for (std::size_t a = 0; a < two.positions.size(); ++a)
    for (std::size_t b = 0; b < two.positions.size(); ++b)
      if (component[a] == 1 && component[b] == 1) {
        EXPECT_NEAR((d.positions[a] - d.positions[b]).norm(), (two.positions[a] - two.positions[b]).norm(),
                    1e-9);
      }
  // The bent (and stretched) box is not moved rigidly: the distance between its far corners changes.
  const std::size_t last = seamed_box(2, 30).positions.size() - 1;
  EXPECT_GT(
      std::abs((d.positions[0] - d.positions[last]).norm() - (two.positions[0] - two.positions[last]).norm()),
      1.0);
}

// A vertex with two open fans whose ends' index sums agree and whose squares' sums differ by 2^32
// (ends 1 and 32769, 98305 and 65537): still open, so welded with its copy and sharing its normal.
TEST(MeshDeform, AVertexWithTwoOpenFansIsFoundOpen) {
  TriangleMesh m;
  const int copy = 98400;
  for (int i = 0; i <= copy; ++i)
    m.positions.emplace_back(2 * std::cos(0.001 * i), 2 * std::sin(0.001 * i), 2 + 6.0 * i / copy);
  m.positions[0] = m.positions[copy] = Vec3(0.5, 0.2, 5);
  m.triangles = {{0, 1, 32769}, {0, 98305, 65537}, {copy, 40000, 50000}};
  const SweepMap map = make_map(straight({0, 0, 0}, {0, 0, 10}), straight({0, 0, 0}, {0, 0, 10}));
  const TriangleMesh d = deform_vertices(m, map);
  EXPECT_LT((d.normals[0] - d.normals[std::size_t(copy)]).norm(), 1e-12);
  EXPECT_GT((d.normals[1] - d.normals[std::size_t(copy)]).norm(), 1e-3);  // not everything is one normal
}

// Deformed in the mesh's own storage, the same bytes as into a new mesh: positions, normals (the
// box's hard edges and seams), UVs and triangles.
TEST(MeshDeform, InPlaceIsTheSameAsIntoANewMesh) {
  TriangleMesh two = seamed_box(2, 30);
  TriangleMesh side = seamed_box(1, 4);
  for (Vec3& p : side.positions) p += Vec3(10, 0, 12);
  two.append(side);
  std::vector<Anchor> anchors(two.positions.size());
  for (std::size_t v = seamed_box(2, 30).positions.size(); v < anchors.size(); ++v)
    anchors[v] = Anchor{14, 0.5};
  const std::vector<Vec3> arc{{0, 0, 0}, {0, 0, 10}, {10, 0, 20}, {25, 0, 22}};
  const SweepMap map = make_map(straight({0, 0, 0}, {0, 0, 30}), clamped_bspline(arc));
  const TriangleMesh d = deform_vertices(two, map, anchors);
  TriangleMesh own = two;
  const TriangleMesh e = deform_vertices(std::move(own), map, anchors);
  ASSERT_EQ(d.positions.size(), e.positions.size());
  EXPECT_TRUE(d.positions == e.positions);
  EXPECT_TRUE(d.normals == e.normals);
  EXPECT_TRUE(d.uvs == e.uvs);
  EXPECT_EQ(d.triangles, e.triangles);
}

// A double-sided shell without normals (a closed surface and its copy wound the other way, at the
// same positions): each side keeps its own normal. Summed across the two (a weld of every
// position), they cancel.
TEST(MeshDeform, ADoubleSidedShellKeepsBothSidesNormals) {
  const TriangleMesh one = capsule({8, 8, 4}, {8, 8, 26}, 3, {16, 16, 31}).mesh;
  TriangleMesh shell = one;
  TriangleMesh back = one;
  for (auto& t : back.triangles) std::swap(t[1], t[2]);
  shell.append(back);
  shell.normals.clear();
  const std::vector<Vec3> arc{{8, 8, 0}, {8, 8, 10}, {18, 8, 20}, {33, 8, 22}};
  const SweepMap map = make_map(straight({8, 8, 0}, {8, 8, 30}), clamped_bspline(arc));
  const TriangleMesh single = deform_vertices(one, map);
  const TriangleMesh both = deform_vertices(shell, map);
  const std::size_t n = one.positions.size();
  double worst = 0;
  for (std::size_t v = 0; v < n; ++v)
    worst = std::max({worst, (both.normals[v] - single.normals[v]).norm(),
                      (both.normals[n + v] + single.normals[v]).norm()});
  EXPECT_LT(worst, 1e-12);
}

// A tube twice too thick for a tight bend folds where its inside passes the bend's centre. Carried
// rigidly where it folds, blended out around, nothing folds, and the places carried wholly rigidly
// keep their shape (scaled as the cross-section is).
TEST(MeshDeform, FarPlacesThatFoldRideRigidlyInstead) {
  const TriangleMesh tube = capsule({8, 8, 4}, {8, 8, 56}, 4, {16, 16, 61}).mesh;
  std::vector<Vec3> arc;
  for (int i = 0; i <= 24; ++i) {
    const double a = 0.9 * M_PI * i / 24;
    arc.emplace_back(6 * std::sin(a), 0, 6 - 6 * std::cos(a));  // half a turn of radius 6
  }
  for (int i = 1; i <= 8; ++i) arc.emplace_back(arc[24] + Vec3(-4.0 * i, 0, 0.6 * i));
  SweepOptions o;
  o.scale = 2;
  const SweepMap map = make_map(straight({8, 8, 4}, {8, 8, 56}), clamped_bspline(arc), o);
  ASSERT_GT(folding_triangles(tube, map), 0u);
  std::vector<Anchor> anchors;
  const std::size_t carried = carry_folds_rigidly(tube, map, anchors);
  EXPECT_GT(carried, 0u);
  EXPECT_LT(carried, tube.positions.size() / 2) << "only the places around the bend's inside";
  EXPECT_EQ(folding_triangles(tube, map, anchors), 0u);
  const TriangleMesh laid = deform_vertices(tube, map, anchors);
  std::vector<std::size_t> rigid;
  for (std::size_t v = 0; v < anchors.size(); ++v)
    if (!anchors[v].swept() && anchors[v].weight >= 1) rigid.push_back(v);
  ASSERT_GE(rigid.size(), 2u);
  for (std::size_t a : rigid)
    for (std::size_t b : rigid)
      if (anchors[a].s == anchors[b].s) {  // one place, one motion
        // Rigid, and scaled as the cross-section is (2).
        EXPECT_NEAR((laid.positions[a] - laid.positions[b]).norm(),
                    2 * (tube.positions[a] - tube.positions[b]).norm(), 1e-6);
      }
}

TEST(MeshDeform, AThickMeshOnATightBendCutsThroughItselfAndAThinOneDoesNot) {
  const TriangleMesh tube = capsule({8, 8, 4}, {8, 8, 56}, 4, {16, 16, 61}).mesh;
  std::vector<Vec3> arc;
  for (int i = 0; i <= 24; ++i) {
    // Most of a turn of radius 6 (1.7 pi): the thin tube's two ends stay 5.4 apart, more than
    // its radius of 2 twice.
    const double a = 1.7 * M_PI * i / 24;
    arc.emplace_back(6 * std::sin(a), 0, 6 - 6 * std::cos(a));
  }
  auto run = [&](double scale) {
    SweepOptions o;
    o.scale = scale;
    const SweepMap map = make_map(straight({8, 8, 4}, {8, 8, 56}), clamped_bspline(arc), o);
    return std::make_pair(folding_triangles(tube, map), self_intersections(deform_vertices(tube, map)));
  };
  const auto thick = run(2.0), thin = run(0.5);
  EXPECT_EQ(self_intersections(tube), 0u);
  EXPECT_GT(thick.first, 0u);   // the map folds: points past the bend's centre
  EXPECT_GT(thick.second, 0u);  // and CGAL finds the surface cutting through itself
  EXPECT_EQ(thin.first, 0u);
  EXPECT_EQ(thin.second, 0u);
}

TEST(MeshIo, UvsSurviveReadingAndDeformation) {
  const fs::path dir = fs::temp_directory_path() / "serpentine_test_deform";
  fs::create_directories(dir);
  const fs::path obj = dir / "quad.obj";
  std::ofstream(obj) << "v 0 -1 -1\nv 10 -1 -1\nv 10 1 1\nv 0 1 1\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n"
                        "f 1/1 2/2 3/3 4/4\n";
  const TriangleMesh m = read_mesh(obj);
  ASSERT_EQ(m.triangles.size(), 2u);
  ASSERT_EQ(m.uvs.size(), 4u);
  // The corner at (10, 1, 1) has OBJ's vt (1, 1): v up from the bottom, ours (glTF's) down from the top.
  const auto corner = std::find(m.positions.begin(), m.positions.end(), Vec3(10, 1, 1));
  ASSERT_NE(corner, m.positions.end());
  const std::size_t k = std::size_t(corner - m.positions.begin());
  EXPECT_NEAR(m.uvs[k].x(), 1, 1e-6);
  EXPECT_NEAR(m.uvs[k].y(), 0, 1e-6);
  const NurbsCurve line = straight({0, 0, 0}, {10, 0, 0});
  const TriangleMesh d = deform_vertices(m, make_map(line, straight({0, 0, 0}, {20, 0, 0})));
  EXPECT_EQ(d.uvs, m.uvs);
  EXPECT_NEAR(d.positions[k].x(), 20, 1e-6);
  ASSERT_EQ(d.normals.size(), 4u);
  std::ofstream(dir / "bad.obj") << "not a mesh\n";
  EXPECT_THROW(read_mesh(dir / "bad.obj"), InputError);
  EXPECT_THROW(read_mesh(dir / "missing.ply"), InputError);
  fs::remove_all(dir);
}

// A cross-section image of a ring around a disc, antialiased, white around: two layers, ring
// first; swept along a straight line they are a pipe and a rod of the predicted volumes, and the
// distances of the 2D field are Euclidean.
TEST(CrossSection, RingAndDiscSweepToAPipeAndARod) {
  const fs::path dir = fs::temp_directory_path() / "serpentine_test_cross_section";
  fs::create_directories(dir);
  RgbaImage image;
  image.width = image.height = 80;
  image.pixels.assign(80 * 80 * 4, 255);
  for (int y = 0; y < 80; ++y)
    for (int x = 0; x < 80; ++x) {
      double ring = 0, disc = 0;  // 4x4 supersampled coverage
      for (int sy = 0; sy < 4; ++sy)
        for (int sx = 0; sx < 4; ++sx) {
          const double r = std::hypot(x + (sx + 0.5) / 4 - 40, y + (sy + 0.5) / 4 - 40);
          ring += (r > 20 && r <= 30) / 16.0;
          disc += (r <= 14) / 16.0;
        }
      std::uint8_t* p = image.at(x, y);
      const double white = 1 - ring - disc;
      p[0] = std::uint8_t(std::lround(255 * white + 40 * ring + 200 * disc));
      p[1] = std::uint8_t(std::lround(255 * white + 40 * ring + 120 * disc));
      p[2] = std::uint8_t(std::lround(255 * white + 160 * ring + 60 * disc));
    }
  std::ofstream(dir / "ring.png", std::ios::binary) << encode_png(image);
  const CrossSection cs = read_png_cross_section(dir / "ring.png", 0.25);  // 20 x 20 world units
  ASSERT_EQ(cs.layers.size(), 2u);
  EXPECT_GT(cs.layers[0].color.b, 2 * cs.layers[0].color.r);  // the ring (40, 40, 160) first
  EXPECT_GT(cs.layers[1].color.r, 2 * cs.layers[1].color.b);
  EXPECT_NEAR(cs.layers[0].outer_radius, 30 * 0.25, 0.4);
  EXPECT_NEAR(cs.layers[1].outer_radius, 14 * 0.25, 0.4);
  // Euclidean distances, within a pixel and a half (0.375): pixel centres stand for pixels, and
  // the edge pixels went to one side or the other. The disc's edge at 3.5, its centre 3.5 inside,
  // a point 2 outside it; the ring's inner edge 5 from the centre.
  EXPECT_NEAR(cs.distance(1, 0, 0), -3.5, 0.375);
  EXPECT_NEAR(cs.distance(1, 3.5, 0), 0, 0.375);
  EXPECT_NEAR(cs.distance(1, 0, 5.5), 2, 0.375);
  EXPECT_NEAR(cs.distance(0, 0, 0), 5, 0.375);
  const NurbsCurve line = straight({0, 0, 0}, {30, 0, 0});
  const SweepCurve target(line, 0.1, Vec3(0, 0, 1));
  GridDeformOptions o;
  o.s_min = -1, o.s_max = 31, o.clip = std::make_pair(0.0, 30.0);
  for (std::size_t k : {0u, 1u}) {
    o.reach = cs.layers[k].outer_radius + 1;
    const TriangleMesh m = mesh_level_set(sweep_cross_section(cs, k, target, nullptr, nullptr, 0.2, o));
    const double r_out = k == 0 ? 7.5 : 3.5, r_in = k == 0 ? 5.0 : 0.0;
    EXPECT_NEAR(signed_volume(m) / (kPi * (r_out * r_out - r_in * r_in) * 30), 1, 0.04) << "layer " << k;
    EXPECT_TRUE(inspect_topology(m, 1e-6).watertight());
  }
  std::ofstream(dir / "blank.png", std::ios::binary)
      << encode_png(RgbaImage{4, 4, std::vector<std::uint8_t>(64, 255)});
  EXPECT_THROW(read_png_cross_section(dir / "blank.png", 0.25), InputError);
  EXPECT_THROW(read_png_cross_section(dir / "missing.png", 0.25), InputError);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace serpentine
