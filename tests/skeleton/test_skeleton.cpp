// SPDX-License-Identifier: GPL-3.0-or-later
// Skeletons against known centrelines, topological regressions of the thinning, the reverse
// subdivision filters' identities, mesh repair, and the real meshes of CGAL's demo data.
#include <gtest/gtest.h>

#include <algorithm>

#include <Eigen/Dense>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <stdexcept>

#include <unistd.h>

#include "serpentine/core/error.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/exporters/mesh_read.h"
#include "serpentine/skeleton/skeleton.h"
#include "serpentine/volume/level_set.h"

namespace serpentine {
namespace {

namespace fs = std::filesystem;

// A 3D arc (a piece of a helix) in world mm.
std::vector<Vec3> helix(double scale, int n = 200) {
  std::vector<Vec3> p;
  for (int i = 0; i < n; ++i) {
    const double t = 2.2 * i / (n - 1);
    p.emplace_back(scale * (10 + 6 * std::cos(t)), scale * (10 + 6 * std::sin(t)), scale * (4 + 3.5 * t));
  }
  return p;
}

double distance_to(const Vec3& q, const std::vector<Vec3>& line) {
  double best = 1e300;
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec3 d = line[i + 1] - line[i];
    const double t = std::clamp((q - line[i]).dot(d) / d.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (q - line[i] - t * d).norm());
  }
  return best;
}

// CGAL's meshes (libcgal-dev's data.tar.gz) by name, read as the skeleton command reads them.
std::vector<TriangleMesh> cgal_meshes(const std::vector<std::string>& names) {
  const fs::path archive = "/usr/share/doc/libcgal-dev/data.tar.gz";
  if (!fs::exists(archive))
    throw std::runtime_error("libcgal-dev's data.tar.gz is missing (bash cmake/setup.sh)");
  const fs::path dir = fs::temp_directory_path() / ("serpentine_cgal_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  std::string cmd = "tar -xzf " + archive.string() + " -C " + dir.string();
  for (const std::string& n : names) cmd += " data/meshes/" + n + ".off";
  if (std::system(cmd.c_str()) != 0) throw std::runtime_error("cannot extract " + cmd);
  std::vector<TriangleMesh> out;
  for (const std::string& n : names) out.push_back(read_mesh_soup(dir / "data/meshes" / (n + ".off")));
  fs::remove_all(dir);
  return out;
}

// A 0/1 mask on `grid`: 1 where `inside` holds at the voxel's world position.
template <class Inside>
Volume mask_of(const VolumeGeometry& grid, Inside inside) {
  Volume v;
  v.geometry = grid;
  v.type = ScalarType::u8;
  v.values.assign(v.geometry.voxel_count(), 0.0f);
  for (int k = 0; k < grid.dims[2]; ++k)
    for (int j = 0; j < grid.dims[1]; ++j)
      for (int i = 0; i < grid.dims[0]; ++i)
        v.values[v.index(i, j, k)] = inside(grid.index_to_world(Vec3(i, j, k)));
  return v;
}

VolumeGeometry unit_grid(const std::array<int, 3>& dims) {
  VolumeGeometry g;
  g.dims = dims;
  return g;
}

// Every voxel within `radius` of the curve: a capsule-ended tube, whose medial axis is the curve.
Volume voxelize(const std::vector<Vec3>& curve, double radius, double spacing) {
  Vec3 lo = curve[0], hi = curve[0];
  for (const Vec3& p : curve) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  lo -= Vec3::Constant(radius + 3 * spacing);
  hi += Vec3::Constant(radius + 3 * spacing);
  VolumeGeometry g;
  g.spacing = Vec3::Constant(spacing);
  g.origin = lo;
  for (int a = 0; a < 3; ++a) g.dims[a] = int(std::ceil((hi[a] - lo[a]) / spacing)) + 1;
  return mask_of(g, [&](const Vec3& p) { return distance_to(p, curve) <= radius; });
}

// Within 1.5 voxels of the centreline away from the ends, and within `ends` voxels over the whole
// length: both skeletons stop short of a rounded end, and extend_path_ends brings them to the
// cap's centre.
void expect_on_centreline(const std::vector<Vec3>& skeleton, const std::vector<Vec3>& truth, double radius,
                          double spacing, const char* what, double ends = 1.5) {
  std::vector<Vec3> inner;
  double run = 0;
  double total = 0;
  for (std::size_t i = 1; i < truth.size(); ++i) total += (truth[i] - truth[i - 1]).norm();
  for (std::size_t i = 0; i < truth.size(); ++i) {
    if (i > 0) run += (truth[i] - truth[i - 1]).norm();
    if (run > radius && run < total - radius) inner.push_back(truth[i]);
  }
  double interior = 0;
  for (const Vec3& q : resample_polyline(inner, 200)) interior = std::max(interior, distance_to(q, skeleton));
  for (const Vec3& q : resample_polyline(skeleton, 400))
    if (distance_to(q, inner) <= distance_to(q, truth) + 1e-9)
      interior = std::max(interior, distance_to(q, truth));
  EXPECT_LT(interior / spacing, 1.5) << what << " off the centreline inside, spacing " << spacing
                                     << ", radius " << radius;
  EXPECT_LT(compare_polylines(skeleton, truth, 0.25 * spacing).hausdorff / spacing, ends)
      << what << " off the centreline at the ends, spacing " << spacing << ", radius " << radius;
}

TEST(Skeleton, BothSkeletonsOfATubeLieOnItsCentreline) {
  for (const double spacing : {1.0, 0.6})
    for (const double radius_voxels : {2.5, 4.0}) {
      const double radius = radius_voxels * spacing;
      const std::vector<Vec3> truth = helix(spacing * 1.5);
      const Volume mask = voxelize(truth, radius, spacing);
      const TriangleMesh mesh = mesh_level_set(level_set_from_mask(mask));
      SkeletonPath thin = main_path(thin_mask(mask), 2 * radius);
      extend_path_ends(thin.points, mesh);
      EXPECT_EQ(thin.branches, 0);
      EXPECT_EQ(thin.loops, 0);
      expect_on_centreline(thin.points, truth, radius, spacing, "thinning");
      const McfResult mcf = mcf_skeleton(mesh, {}, "tube");
      EXPECT_TRUE(mcf.converged);
      SkeletonPath flow = main_path(mcf.graph, 2 * radius);
      extend_path_ends(flow.points, mcf.mesh);
      EXPECT_EQ(flow.branches, 0);
      // CGAL's flow collapses edges in the order of a std::set of Polyhedron_3 handles, that is by
      // heap address, so its ends move from run to run: on tubes 2.5 voxels in radius they landed
      // 1.4 to 2.4 voxels off the centreline over 30 runs each (0.6 to 0.8 at 4 voxels). Its ends
      // are held to one radius.
      expect_on_centreline(flow.points, truth, radius, spacing, "flow", std::max(1.5, radius_voxels));
      // The smoothed curve stays on the centreline too.
      const NurbsCurve smooth = smooth_skeleton(thin.points, spacing);
      std::vector<Vec3> sampled;
      for (int i = 0; i <= 100; ++i)
        sampled.push_back(smooth.point(smooth.u_min() + (smooth.u_max() - smooth.u_min()) * i / 100));
      expect_on_centreline(sampled, truth, radius, spacing, "smoothed thinning");
    }
}

// A straight structure between `a` and `b` on a grid of `spacing`: a capsule (every point within
// `radius` of the segment; its medial axis ends at a and b, the caps' centres) or a flat-ended
// cylinder (its curve skeleton's ends are the centres of its two faces, a and b).
Volume straight_structure(const Vec3& a, const Vec3& b, double radius, const Vec3& spacing, bool capsule) {
  const Vec3 lo = a.cwiseMin(b) - Vec3::Constant(radius + 3 * spacing.maxCoeff());
  const Vec3 hi = a.cwiseMax(b) + Vec3::Constant(radius + 3 * spacing.maxCoeff());
  VolumeGeometry g;
  g.spacing = spacing;
  g.origin = lo;
  for (int k = 0; k < 3; ++k) g.dims[k] = int(std::ceil((hi[k] - lo[k]) / spacing[k])) + 1;
  const Vec3 axis = (b - a).normalized();
  const double length = (b - a).norm();
  return mask_of(g, [&](const Vec3& p) {
    const double t = (p - a).dot(axis);
    if (capsule) return distance_to(p, {a, b}) <= radius;
    return t >= 0 && t <= length && (p - a - t * axis).norm() <= radius;
  });
}

// Both ends of a path against the two true ends, in either order: the larger miss.
double end_error(const std::vector<Vec3>& path, const Vec3& a, const Vec3& b) {
  const double forward = std::max((path.front() - a).norm(), (path.back() - b).norm());
  const double backward = std::max((path.front() - b).norm(), (path.back() - a).norm());
  return std::min(forward, backward);
}

// The skeletons end where the structure ends (issue: exact ends): a rounded end at its cap's
// centre, a flat end at its face's centre, within a voxel, for the thinning, the flow and the
// smoothed curve, at radii of 2.5 to 8 voxels, in three orientations, on isotropic and
// anisotropic voxels.
TEST(SkeletonEnds, CapsulesAndFlatCylindersEndAtTheirTrueEnds) {
  const std::vector<Vec3> directions{Vec3(1, 0, 0), Vec3(1, 1, 0).normalized(), Vec3(1, 2, 3).normalized()};
  int case_number = 0;
  for (const bool capsule : {true, false})
    for (const double radius_voxels : {2.5, 4.0, 6.0, 8.0})
      for (const Vec3& direction : directions) {
        const bool anisotropic = case_number++ % 2 == 1;
        const Vec3 spacing = anisotropic ? Vec3(0.8, 0.8, 1.2) : Vec3(1, 1, 1);
        const double voxel = spacing.minCoeff(), radius = radius_voxels * voxel;
        const Vec3 a(0, 0, 0), b = a + (6 * radius + 12 * voxel) * direction;
        const Volume mask = straight_structure(a, b, radius, spacing, capsule);
        const TriangleMesh mesh = mesh_level_set(level_set_from_mask(mask));
        SkeletonOptions options;
        options.cross_check = true;
        const StructureSkeleton k = structure_skeleton(mesh, &mask, voxel, "straight", options);
        const auto what = [&] {
          return testing::Message() << (capsule ? "capsule" : "flat-ended cylinder") << ", radius "
                                    << radius_voxels << " voxels, direction " << direction.transpose()
                                    << (anisotropic ? ", anisotropic" : "");
        };
        const std::vector<Vec3> curve{k.curve.point(k.curve.u_min()), k.curve.point(k.curve.u_max())};
        const double flow = end_error(k.flow_path->points, a, b) / voxel;
        const double thin = end_error(k.thin_path->points, a, b) / voxel;
        const double smooth = end_error(curve, a, b) / voxel;
        // Measured worst (docs/skeletons.md, "Tests"): capsules, the flow 0.26 voxels, the
        // smoothed curve 0.92, the thinning 0.92 on isotropic voxels and 3.00 on anisotropic ones
        // (a spur along the resampled wall; the flow is chosen there); flat ends from 4 voxels up,
        // the flow 0.93 and the thinning 1.28 (3.17 on anisotropic voxels since the level set is
        // built on the volume's own voxels: the smoothed face meshes differently there, and the
        // curve, which takes the flow, stays within 1.5); the thinnest flat ends (2.5 voxels, the
        // rim rounds off most of the face) 2.11 and 3.00.
        const bool thinnest_flat = !capsule && radius_voxels < 3;
        if (capsule) {
          EXPECT_LT(flow, 1.0) << "flow: " << what();
          EXPECT_LT(smooth, 1.0) << "smoothed: " << what();
          EXPECT_LT(thin, anisotropic ? 3.1 : 1.0) << "thinning: " << what();
        } else {
          EXPECT_LT(flow, thinnest_flat ? 2.2 : 1.0) << "flow: " << what();
          EXPECT_LT(smooth, thinnest_flat ? 3.1 : 1.5) << "smoothed: " << what();
          EXPECT_LT(thin, thinnest_flat || anisotropic ? 3.2 : 1.5) << "thinning: " << what();
        }
        if (radius_voxels >= 4) {
          for (const PathEnd& e : k.ends)
            EXPECT_EQ(path_end_name(e.kind), std::string(capsule ? "rounded" : "flat")) << what();
        }
        EXPECT_EQ(k.path.branches, 0) << what();
      }
}

// A cylinder's side, open at both ends: `around` segments, `along` rings from z = 0 to `length`.
TriangleMesh open_tube(double radius, double length, int around, int along) {
  TriangleMesh m;
  for (int j = 0; j <= along; ++j)
    for (int i = 0; i < around; ++i) {
      const double t = 2 * 3.14159265358979 * i / around;
      m.positions.emplace_back(radius * std::cos(t), radius * std::sin(t), length * j / along);
    }
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      const int a = j * around + i, b = j * around + (i + 1) % around;
      m.triangles.push_back({a, b, b + around});
      m.triangles.push_back({a, b + around, a + around});
    }
  return m;
}

// Open surfaces (issue: a vessel exported open at its inlets and outlets): each boundary loop is
// capped for the flow and its centre becomes the skeleton's end.
TEST(SkeletonEnds, OpenTubesEndAtTheirOpeningsCentres) {
  const TriangleMesh tube = open_tube(5, 40, 40, 40);
  const StructureSkeleton k = structure_skeleton(tube, nullptr, 0, "open tube");
  ASSERT_EQ(k.flow->repair.open_ends.size(), 2u);
  for (const OpenEnd& o : k.flow->repair.open_ends) {
    EXPECT_NEAR(o.radius, 5, 1e-9);
    EXPECT_NEAR(std::abs(o.normal.z()), 1, 1e-9);
  }
  EXPECT_LT(end_error(k.path.points, Vec3(0, 0, 0), Vec3(0, 0, 40)), 0.5 * k.voxel);
  for (const PathEnd& e : k.ends) EXPECT_STREQ(path_end_name(e.kind), "open");
  EXPECT_EQ(k.path.branches, 0);

  // An open Y: a Y of tubes with its three arms cut open short of their tips.
  const Vec3 centre(20, 20, 10);
  const std::vector<Vec3> tips{Vec3(20, 2, 10), Vec3(36, 30, 10), Vec3(4, 30, 10)};
  const Volume y = mask_of(unit_grid({40, 40, 20}), [&](const Vec3& q) {
    return std::any_of(tips.begin(), tips.end(), [&](const Vec3& t) {
      return distance_to(q, {centre, t}) <= 3.5;
    });
  });
  LevelSetOptions unsmoothed;
  unsmoothed.smoothing = 0;
  const TriangleMesh closed = mesh_level_set(level_set_from_mask(y, unsmoothed));
  std::vector<Vec3> openings;
  for (const Vec3& t : tips)
    openings.push_back(centre + ((t - centre).norm() - 5) * (t - centre).normalized());
  TriangleMesh open;
  open.positions = closed.positions;
  for (const auto& tri : closed.triangles) {
    const Vec3 c = (closed.positions[std::size_t(tri[0])] + closed.positions[std::size_t(tri[1])] +
                    closed.positions[std::size_t(tri[2])]) /
                   3;
    bool cut = false;
    for (std::size_t i = 0; i < tips.size(); ++i)
      cut = cut || (c - openings[i]).dot((tips[i] - centre).normalized()) > 0;
    if (!cut) open.triangles.push_back(tri);
  }
  const StructureSkeleton ky = structure_skeleton(open, nullptr, 0, "open Y");
  EXPECT_EQ(ky.flow->repair.open_ends.size(), 3u);
  EXPECT_EQ(ky.path.branches, 1);
  EXPECT_EQ(ky.path.branch_nodes, 1);
  for (const PathEnd& e : ky.ends) {
    EXPECT_STREQ(path_end_name(e.kind), "open");
    double nearest = 1e300;
    for (const Vec3& o : openings) nearest = std::min(nearest, (e.point - o).norm());
    EXPECT_LT(nearest, 1.0) << "an end at an opening's centre";
  }
}

// End points chosen by the user (structure.ends, skeleton --from --to): on CGAL's elephant, from
// the tip of the trunk to the tip of the tail, not the longest path (trunk to a hind foot).
TEST(SkeletonEnds, ChosenEndsOnTheElephant) {
  const TriangleMesh mesh = cgal_meshes({"elephant"}).at(0);
  const Vec3 trunk(0.19, 0.47, 0.10), tail(0.30, -0.29, -0.25);
  const StructureSkeleton longest = structure_skeleton(mesh, nullptr, 0, "elephant.off");
  SkeletonOptions options;
  options.ends = std::pair{trunk, tail};
  const StructureSkeleton chosen = structure_skeleton(mesh, nullptr, 0, "elephant.off", options);
  EXPECT_LT(end_error(chosen.path.points, trunk, tail), 0.05);
  EXPECT_GT(end_error(longest.path.points, trunk, tail), 0.2) << "the longest path ends at a foot";
  for (const Vec3& p : chosen.path.points) EXPECT_GT(p.y(), -0.34) << "down no leg";
}

// The deformation's frames along the skeleton curve are the curve stage's rotation-minimizing
// frames: orthonormal, tangent along the curve, and no roll about it between samples (the normal
// changes only as much as the tangent turns).
TEST(Skeleton, SmoothedCurveCarriesRotationMinimizingFrames) {
  const double spacing = 1.0;
  const std::vector<Vec3> truth = helix(1.5);
  const SkeletonPath thin = main_path(thin_mask(voxelize(truth, 3.0, spacing)), 6.0);
  const NurbsCurve curve = smooth_skeleton(thin.points, spacing);
  const ArcLength arc(curve);
  // Samples far enough apart (about 1.5 mm) that the helix's torsion would roll a Frenet frame by
  // 0.07 between them.
  const std::vector<Frame> frames = curve_frames(curve, arc, 20, Vec3(0, 0, 1));
  ASSERT_EQ(frames.size(), 20u);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    const Frame& f = frames[i];
    EXPECT_NEAR(f.tangent.norm(), 1, 1e-9);
    EXPECT_NEAR(f.tangent.dot(f.normal), 0, 1e-9);
    EXPECT_NEAR(f.binormal.dot(f.tangent.cross(f.normal)), 1, 1e-9);
    const Vec3 d = curve.derivatives(f.u, 1)[1].normalized();
    EXPECT_GT(d.dot(f.tangent), 0.999);
    if (i == 0) continue;
    // Rotation minimizing: the normal's change has no component about the tangent beyond what the
    // tangent's own turn forces (a frame with roll would add a twist term).
    const Frame& g = frames[i - 1];
    const double roll = (f.normal - g.normal).dot(0.5 * (f.binormal + g.binormal));
    EXPECT_LT(std::abs(roll), 0.005) << "frame " << i;
  }
}

std::vector<unsigned char> box_voxels(const std::array<int, 3>& dims, const std::array<int, 3>& lo,
                                      const std::array<int, 3>& hi) {
  std::vector<unsigned char> v(
      std::size_t{1} * std::size_t(dims[0]) * std::size_t(dims[1]) * std::size_t(dims[2]), 0);
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) v[std::size_t(i + dims[0] * (j + dims[1] * k))] = 1;
  return v;
}

std::size_t count(const std::vector<unsigned char>& v) {
  return std::size_t(std::count(v.begin(), v.end(), 1));
}

// scikit-image issues 3757 and 6513: a thick bar and a solid cube must not vanish.
TEST(Thinning, ThickBarAndCubeKeepASkeleton) {
  std::vector<unsigned char> bar = box_voxels({4, 4, 20}, {0, 0, 0}, {3, 3, 19});
  thin_voxels(bar, {4, 4, 20});
  EXPECT_GE(count(bar), 10u) << "the 4x4x20 bar keeps a line along its length";
  std::vector<unsigned char> cube = box_voxels({12, 12, 12}, {1, 1, 1}, {10, 10, 10});
  thin_voxels(cube, {12, 12, 12});
  EXPECT_GE(count(cube), 1u);
  // A single voxel and a one-voxel line are already thin.
  std::vector<unsigned char> line = box_voxels({3, 3, 9}, {1, 1, 1}, {1, 1, 7});
  thin_voxels(line, {3, 3, 9});
  EXPECT_EQ(count(line), 7u);
}

TEST(Thinning, TorusKeepsItsLoopAndAYIsBranched) {
  const Volume torus = mask_of(unit_grid({40, 40, 16}), [](const Vec3& p) {
    return std::hypot(std::hypot(p.x() - 19.5, p.y() - 19.5) - 13, p.z() - 7.5) <= 4;
  });
  const SkeletonGraph g = thin_mask(torus);
  const SkeletonPath p = main_path(g, 6);
  EXPECT_EQ(p.loops, 1) << "the torus's skeleton is a ring: one loop, cut";
  EXPECT_EQ(p.branches, 0);
  // The cut ring is most of the circumference 2·pi·13.
  double length = 0;
  for (std::size_t i = 1; i < p.points.size(); ++i) length += (p.points[i] - p.points[i - 1]).norm();
  EXPECT_GT(length, 0.85 * 2 * 3.14159 * 13);

  const Vec3 centre(20, 20, 10);
  const std::vector<std::vector<Vec3>> arms{
      {centre, Vec3(20, 2, 10)}, {centre, Vec3(36, 30, 10)}, {centre, Vec3(4, 30, 10)}};
  const Volume y = mask_of(unit_grid({40, 40, 20}), [&](const Vec3& q) {
    return std::any_of(arms.begin(), arms.end(), [&](const auto& arm) { return distance_to(q, arm) <= 3; });
  });
  const SkeletonPath py = main_path(thin_mask(y), 6);
  EXPECT_EQ(py.branches, 1) << "a Y: the main path through two arms, the third a branch";
  EXPECT_EQ(py.branch_nodes, 1) << "one junction";
  EXPECT_EQ(py.loops, 0);
}

// A graph built by hand, so every node's place is known: a main line of 11 nodes along x, a side
// branch of 5 nodes up from node 5, a spur of one node (0.5 long) off node 3.
TEST(MainPath, EveryNodeKnowsWhereItHangsFromAndWhetherItIsABranch) {
  SkeletonGraph g;
  for (int i = 0; i <= 10; ++i) g.nodes.emplace_back(i, 0, 0);
  for (int i = 0; i < 10; ++i) g.edges.emplace_back(i, i + 1);
  for (int i = 1; i <= 5; ++i) g.nodes.emplace_back(5, i, 0);  // nodes 11..15
  g.edges.emplace_back(5, 11);
  for (int i = 11; i < 15; ++i) g.edges.emplace_back(i, i + 1);
  g.nodes.emplace_back(3, 0, 0.5);  // node 16: a spur
  g.edges.emplace_back(3, 16);
  g.nodes.emplace_back(40, 40, 40);  // node 17: another component
  const SkeletonPath p = main_path(g, 1.0);
  EXPECT_EQ(p.branches, 1);
  ASSERT_EQ(p.in_branch.size(), g.nodes.size());
  for (int v = 0; v <= 10; ++v) {
    EXPECT_EQ(p.attachment[std::size_t(v)], v);
    EXPECT_FALSE(p.in_branch[std::size_t(v)]);
  }
  for (int v = 11; v <= 15; ++v) {
    EXPECT_EQ(p.attachment[std::size_t(v)], 5);
    EXPECT_TRUE(p.in_branch[std::size_t(v)]);
    EXPECT_DOUBLE_EQ(p.hang[std::size_t(v)], v - 10);
  }
  EXPECT_EQ(p.attachment[16], 3);
  EXPECT_FALSE(p.in_branch[16]) << "a spur shorter than the spur length is a bump, not a branch";
  EXPECT_EQ(p.attachment[17], -1);
  EXPECT_FALSE(p.in_branch[17]);
}

TEST(ReverseSubdivision, FiltersInvertSubdivisionAndKeepItsDetailsApart) {
  for (const int m : {4, 5, 9, 17}) {
    const Eigen::MatrixXd p = subdivision_matrix(m);
    const auto [a, b] = reverse_subdivision_filters(m);
    EXPECT_LT((a * p - Eigen::MatrixXd::Identity(m, m)).cwiseAbs().maxCoeff(), 1e-12) << m;
    EXPECT_LT((b * p).cwiseAbs().maxCoeff(), 1e-12) << m;
    // Rows of P sum to one (subdivision is affine), so A's rows do too.
    EXPECT_LT((a.rowwise().sum() - Eigen::VectorXd::Ones(m)).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(ReverseSubdivision, SmoothingAJaggedCurveBringsItCloserToTheTrueOne) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> jitter(-0.5, 0.5);
  const std::vector<Vec3> truth = helix(2.0, 400);
  std::vector<Vec3> jagged;
  for (const Vec3& p : resample_polyline(truth, 120))  // voxel-like steps: rounded to the grid
    jagged.emplace_back(std::round(p.x() + jitter(rng)), std::round(p.y() + jitter(rng)),
                        std::round(p.z() + jitter(rng)));
  const NurbsCurve smooth = smooth_skeleton(jagged, 1.0, 3);
  std::vector<Vec3> sampled;
  for (int i = 0; i <= 300; ++i)
    sampled.push_back(smooth.point(smooth.u_min() + (smooth.u_max() - smooth.u_min()) * i / 300));
  const double before = compare_polylines(jagged, truth, 0.2).mean,
               after = compare_polylines(sampled, truth, 0.2).mean;
  EXPECT_LT(after, 0.6 * before) << before << " -> " << after;
}

TEST(CompareCurves, ParallelLinesAreTheirOffsetApart) {
  const std::vector<Vec3> a{Vec3(0, 0, 0), Vec3(10, 0, 0)}, b{Vec3(0, 2, 0), Vec3(10, 2, 0)};
  const CurveDistance d = compare_polylines(a, b, 0.1);
  EXPECT_NEAR(d.hausdorff, 2, 1e-9);
  EXPECT_NEAR(d.mean, 2, 1e-9);
  // A longer line: the overhang is the Hausdorff distance.
  const CurveDistance e = compare_polylines(a, {Vec3(0, 0, 0), Vec3(13, 0, 0)}, 0.1);
  EXPECT_NEAR(e.hausdorff, 3, 1e-9);
}

TriangleMesh cube_soup(double size, const Vec3& at) {
  // Twelve triangles, each with its own three vertices (a soup, as STL gives it).
  TriangleMesh m;
  const int quads[6][4] = {{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                           {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}};
  auto corner = [&](int c) -> Vec3 {
    return at + size * Vec3(double(c & 1), double((c >> 1) & 1), double((c >> 2) & 1));
  };
  for (const auto& q : quads)
    for (const auto& t : {std::array<int, 3>{q[0], q[1], q[2]}, std::array<int, 3>{q[0], q[2], q[3]}}) {
      const int base = int(m.positions.size());
      for (int c : t) m.positions.push_back(corner(c));
      m.triangles.push_back({base, base + 1, base + 2});
    }
  return m;
}

TEST(MeshRepair, SoupsAreMergedSmallComponentsDroppedAndOpenMeshesRefused) {
  const TriangleMesh tube = mesh_level_set(level_set_from_mask(voxelize(helix(1.0), 2.5, 1.0)));
  // A soup of the tube plus a far-away little cube.
  TriangleMesh soup;
  for (const auto& t : tube.triangles) {
    const int base = int(soup.positions.size());
    for (int v : t) soup.positions.push_back(tube.positions[std::size_t(v)]);
    soup.triangles.push_back({base, base + 1, base + 2});
  }
  const TriangleMesh cube = cube_soup(1.0, Vec3(100, 100, 100));
  const int base = int(soup.positions.size());
  soup.positions.insert(soup.positions.end(), cube.positions.begin(), cube.positions.end());
  for (auto t : cube.triangles) soup.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  const McfResult r = mcf_skeleton(soup, {}, "soup.stl");
  EXPECT_GT(r.repair.merged_vertices, tube.positions.size());
  EXPECT_EQ(r.repair.dropped_components, 1u);
  EXPECT_FALSE(r.repair.warnings.empty());
  // The soup merged back to the tube's vertices (a few more where orienting split a pinched vertex).
  EXPECT_GE(r.mesh.positions.size(), tube.positions.size());
  EXPECT_LE(r.mesh.positions.size(), tube.positions.size() * 101 / 100);
  EXPECT_GT(r.graph.nodes.size(), 5u);
  // Every mesh vertex belongs to exactly one skeleton node.
  std::vector<int> owner(r.mesh.positions.size(), 0);
  for (const auto& c : r.graph.correspondence)
    for (int v : c) ++owner[std::size_t(v)];
  EXPECT_EQ(std::count(owner.begin(), owner.end(), 1), std::ptrdiff_t(owner.size()));

  // A small hole is filled; a large one is refused, naming the file.
  TriangleMesh holed = tube;
  holed.triangles.erase(holed.triangles.begin());
  EXPECT_EQ(mcf_skeleton(holed, {}, "holed.obj").repair.filled_holes, 1u);
  // The tube's inner half along its whole length (the wall nearer the helix's axis): a trough.
  TriangleMesh open = tube;
  open.triangles.clear();
  for (const auto& t : tube.triangles) {
    const Vec3 c = (tube.positions[std::size_t(t[0])] + tube.positions[std::size_t(t[1])] +
                    tube.positions[std::size_t(t[2])]) /
                   3;
    if (std::hypot(c.x() - 10, c.y() - 10) < 6) open.triangles.push_back(t);
  }
  try {
    mcf_skeleton(open, {}, "open.obj");
    ADD_FAILURE() << "an open mesh was skeletonized";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("open.obj"), std::string::npos) << e.what();
  }
  TriangleMesh bad = tube;
  bad.positions[0].x() = std::nan("");
  EXPECT_THROW(mcf_skeleton(bad, {}, "nan.obj"), InputError);
}

// A closed tube around a circle of radius 20 that runs on past a full turn by `overlap` radians:
// its last stretch passes through its first.
TriangleMesh looped_tube(double overlap) {
  TriangleMesh m;
  const int around = 16, along = 200;
  for (int j = 0; j <= along; ++j) {
    const double t = (2 * 3.14159265358979 + overlap) * j / along;
    const Vec3 c(20 * std::cos(t), 20 * std::sin(t), 0), radial(std::cos(t), std::sin(t), 0);
    for (int i = 0; i < around; ++i) {
      const double a = 2 * 3.14159265358979 * i / around;
      m.positions.push_back(c + 3 * (std::cos(a) * radial + std::sin(a) * Vec3(0, 0, 1)));
    }
  }
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      const int a = j * around + i, b = j * around + (i + 1) % around;
      m.triangles.push_back({a, b + around, b});
      m.triangles.push_back({a, a + around, b + around});
    }
  for (const int ring : {0, along}) {  // fans closing the ends
    const int centre = int(m.positions.size());
    Vec3 c = Vec3::Zero();
    for (int i = 0; i < around; ++i) c += m.positions[std::size_t(ring * around + i)] / around;
    m.positions.push_back(c);
    for (int i = 0; i < around; ++i) {
      const int a = ring * around + i, b = ring * around + (i + 1) % around;
      m.triangles.push_back(ring == 0 ? std::array<int, 3>{centre, a, b} : std::array<int, 3>{centre, b, a});
    }
  }
  return m;
}

// A mesh that passes through itself much is broken and refused with the hint; a few crossings
// are warned of.
TEST(MeshRepair, SelfIntersectingMeshesAreRefusedOrWarned) {
  try {
    mcf_skeleton(looped_tube(1.0), {}, "looped.obj");
    ADD_FAILURE() << "a tube running through itself was skeletonized";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("looped.obj"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("pass through itself"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("structure.axis"), std::string::npos) << e.what();
  }
  const McfResult open_circle = mcf_skeleton(looped_tube(-0.5), {}, "arc.obj");
  for (const std::string& w : open_circle.repair.warnings)
    EXPECT_EQ(w.find("passes through itself"), std::string::npos) << w;
}

// CGAL's own demo meshes (libcgal-demo): skeletonized without crashing, a graph spanning the shape.
TEST(Skeleton, CgalDemoMeshes) {
  const std::vector<std::string> names{"elephant", "cactus", "pipe"};
  const std::vector<TriangleMesh> meshes = cgal_meshes(names);
  for (std::size_t m = 0; m < names.size(); ++m) {
    const std::string& name = names[m];
    const TriangleMesh& mesh = meshes[m];
    const McfResult r = mcf_skeleton(mesh, {}, name);
    Vec3 lo = mesh.positions[0], hi = lo;
    for (const Vec3& p : mesh.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
    const SkeletonPath p = main_path(r.graph, 0.05 * (hi - lo).norm());
    double length = 0;
    for (std::size_t i = 1; i < p.points.size(); ++i) length += (p.points[i] - p.points[i - 1]).norm();
    EXPECT_GT(length, 0.3 * (hi - lo).norm()) << name;
    EXPECT_GT(r.graph.nodes.size(), 10u) << name;
    for (const Vec3& q : r.graph.nodes) {
      EXPECT_TRUE((q.array() >= lo.array() - 1e-6).all() && (q.array() <= hi.array() + 1e-6).all()) << name;
    }
    if (name == "pipe") {
      EXPECT_EQ(p.loops, 1) << "the pipe is a hollow tube: its skeleton is a ring around the bore";
    } else {
      EXPECT_GT(p.branches, 0) << name << " has limbs";
    }
  }
}

// The branch rule on CGAL's meshes against CGAL's own example program (simple_mcfskel_example on
// the same files, its graph pruned by the same rule and spur length; docs/skeletons.md,
// "Branches"): hand 0 junctions, cactus 2, femur 1 (in two of three runs; the example is not
// deterministic), elephant 11 junctions and 7 ends in the example's graph, 10 and 7 here. The flow
// is deterministic: a second run gives the same graph.
TEST(Skeleton, BranchesOfCgalMeshesAsCgalsExampleCountsThem) {
  const std::vector<TriangleMesh> meshes = cgal_meshes({"hand", "cactus", "femur", "elephant"});
  struct Expected {
    const char* name;
    int branches, branch_nodes, loops;
  };
  const Expected expected[] = {
      {"hand", 0, 0, 0}, {"cactus", 2, 2, 0}, {"femur", 1, 1, 0}, {"elephant", 5, 10, 3}};
  for (std::size_t i = 0; i < meshes.size(); ++i) {
    const Expected& e = expected[i];
    const TriangleMesh& mesh = meshes[i];
    const StructureSkeleton k = structure_skeleton(mesh, nullptr, 0, e.name);
    EXPECT_EQ(k.path.branches, e.branches) << e.name;
    EXPECT_EQ(k.path.branch_nodes, e.branch_nodes) << e.name;
    EXPECT_EQ(k.path.loops, e.loops) << e.name;
    const bool warned = std::any_of(k.warnings.begin(), k.warnings.end(), [](const std::string& w) {
      return w.find("branched") != std::string::npos;
    });
    EXPECT_EQ(warned, e.branches > 0) << e.name;
    const StructureSkeleton again = structure_skeleton(mesh, nullptr, 0, e.name);
    EXPECT_EQ(again.flow->graph.nodes, k.flow->graph.nodes) << e.name << ": the flow is deterministic";
    EXPECT_EQ(again.flow->graph.edges, k.flow->graph.edges) << e.name;
  }
}

}  // namespace
}  // namespace serpentine
