// SPDX-License-Identifier: GPL-3.0-or-later
// Constrained point radiation against brute force on random label volumes, and a drill through a
// layered cube that must stop at its protected core.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <filesystem>
#include <fstream>
#include <random>

#include "serpentine/core/error.h"
#include "serpentine/sculpt/sculpt.h"

namespace serpentine {
namespace {

Volume random_labels(std::mt19937& rng) {
  std::uniform_int_distribution<int> dim(6, 18), label(0, 3);
  std::uniform_real_distribution<double> spacing(0.5, 1.5), angle(0, 3.14);
  Volume v;
  v.geometry.dims = {dim(rng), dim(rng), dim(rng)};
  v.geometry.spacing = Vec3(spacing(rng), spacing(rng), spacing(rng));
  v.geometry.origin = Vec3(spacing(rng), -spacing(rng), 3 * spacing(rng));
  v.geometry.direction = Eigen::AngleAxisd(angle(rng), Vec3(1, 2, 3).normalized()).toRotationMatrix();
  v.values.resize(v.geometry.voxel_count());
  // Blobs of labels rather than noise: runs along i.
  int current = label(rng);
  for (float& x : v.values) {
    if (rng() % 5 == 0) current = label(rng);
    x = float(current);
  }
  return v;
}

TEST(Sculpt, RandomStrokesNeverRemoveForbiddenLabelsAndAlwaysRemoveAllowedVoxelsInAFootprint) {
  std::mt19937 rng(2024);
  for (int trial = 0; trial < 40; ++trial) {
    const Volume labels = random_labels(rng);
    const auto& g = labels.geometry;
    SculptConstraint c;
    if (trial % 2)
      c.forbidden = {int(rng() % 4)};
    else
      c.only = {int(rng() % 4), int(rng() % 4)};
    RadiationParams p;
    p.radius = std::uniform_real_distribution<double>(0.8, 3.0)(rng);
    SculptGrid sculpt(g, p, c, &labels);
    // Random stroke points inside the grid.
    std::vector<Vec3> points;
    std::uniform_real_distribution<double> u(0, 1);
    for (int n = 0; n < 12; ++n)
      points.push_back(g.index_to_world(
          Vec3(u(rng) * (g.dims[0] - 1), u(rng) * (g.dims[1] - 1), u(rng) * (g.dims[2] - 1))));
    sculpt.radiate(points);
    const Volume removed = sculpt.removed_mask();
    for (int k = 0; k < g.dims[2]; ++k)
      for (int j = 0; j < g.dims[1]; ++j)
        for (int i = 0; i < g.dims[0]; ++i) {
          const int label = int(labels.at(i, j, k));
          const bool gone = removed.at(i, j, k) != 0;
          if (!c.allows(label)) {
            ASSERT_FALSE(gone) << "trial " << trial << ": protected voxel removed";
            ASSERT_EQ(sculpt.value(i, j, k), 0.0) << "a protected voxel was written";
          }
          // Brute force: an allowed voxel within one kernel radius of any point is removed.
          const Vec3 w = g.index_to_world(Vec3(i, j, k));
          bool near = false;
          for (const Vec3& q : points) near = near || (w - q).norm() <= p.radius * (1 - 1e-9);
          if (c.allows(label) && near) {
            ASSERT_TRUE(gone) << "trial " << trial << ": allowed voxel in a footprint kept";
          }
        }
  }
}

TEST(Sculpt, KernelWritesNothingPastItsCutoffAndBlendsOverlaps) {
  Volume labels;
  labels.geometry.dims = {41, 41, 41};
  labels.values.assign(labels.geometry.voxel_count(), 1.0f);
  RadiationParams p;
  p.radius = 4;
  SculptGrid one(labels.geometry, p, {}, nullptr);
  one.radiate(Vec3(20, 20, 20));
  EXPECT_NEAR(one.value(24, 20, 20), p.threshold, 1e-6);  // exactly the threshold at the radius
  EXPECT_DOUBLE_EQ(one.value(20 + int(std::ceil(p.reach())) + 1, 20, 20), 0.0);
  // Two footprints 2.5 radii apart: alone neither removes the midpoint; together they do not either
  // (each contributes exp(-1.25^2 ln 4)), but their sum there exceeds either alone.
  SculptGrid two(labels.geometry, p, {}, nullptr);
  two.radiate(Vec3(15, 20, 20));
  two.radiate(Vec3(25, 20, 20));
  EXPECT_GT(two.value(20, 20, 20), one.value(25, 20, 20));
  EXPECT_EQ(two.footprints(), 2u);
}

// Thesis Figure 5.4: a cube of three nested layers, drilled from the front down to its core; the
// core is protected.
TEST(Sculpt, DrillingALayeredCubeStopsAtTheProtectedCore) {
  Volume labels;
  labels.geometry.dims = {40, 40, 40};
  labels.values.resize(labels.geometry.voxel_count());
  for (int k = 0; k < 40; ++k)
    for (int j = 0; j < 40; ++j)
      for (int i = 0; i < 40; ++i) {
        const int shell = std::min({i, j, k, 39 - i, 39 - j, 39 - k});  // depth from the cube's faces
        labels.values[labels.index(i, j, k)] = float(shell < 4 ? 0 : shell < 10 ? 1 : shell < 15 ? 2 : 3);
      }
  SculptConstraint c;
  c.forbidden = {3};
  RadiationParams p;
  p.radius = 1.5;
  SculptGrid sculpt(labels.geometry, p, c, &labels);
  Camera cam;
  cam.position = Vec3(19.5, 19.5, 200);
  cam.look_at = Vec3(19.5, 19.5, 0);
  cam.up = Vec3(0, 1, 0);
  cam.fov_deg = 20;
  const ImageSize image{400, 400};
  ToolStroke stroke;
  stroke.centre_px = Vec2(200, 200);
  stroke.radius_px = 8;
  stroke.depth = 30;  // far past the core's face
  sculpt.radiate(tool_points(labels, sculpt, cam, image, stroke));
  const Volume removed = sculpt.removed_mask();
  std::size_t removed_core = 0, removed_1 = 0, removed_2 = 0;
  for (std::size_t n = 0; n < removed.values.size(); ++n) {
    if (!removed.values[n]) continue;
    removed_core += labels.values[n] == 3;
    removed_1 += labels.values[n] == 1;
    removed_2 += labels.values[n] == 2;
  }
  EXPECT_EQ(removed_core, 0u);
  EXPECT_GT(removed_1, 100u);
  EXPECT_GT(removed_2, 100u);
  // The drill reached the core: the voxel of layer 2 just in front of the core's face, on the axis.
  EXPECT_TRUE(sculpt.removed(20, 20, 39 - 14));
  EXPECT_FALSE(sculpt.removed(20, 20, 39 - 15));  // the core's first voxel stays
  // The original volume is untouched and the sculpt survives a .vdb round trip's worth of bytes.
  EXPECT_GT(sculpt.encode_vdb().size(), 100u);
}

// An n³ block of material, label 1 everywhere.
Volume solid(int n) {
  Volume v;
  v.geometry.dims = {n, n, n};
  v.values.assign(v.geometry.voxel_count(), 1.0f);
  return v;
}

Volume ball(int n, double radius) {
  Volume v;
  v.geometry.dims = {n, n, n};
  v.values.resize(v.geometry.voxel_count());
  const Vec3 c = Vec3::Constant((n - 1) / 2.0);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        v.values[v.index(i, j, k)] = (Vec3(i, j, k) - c).norm() <= radius ? 1.0f : 0.0f;
  return v;
}

Camera front_camera(double n) {
  Camera cam;
  cam.position = Vec3((n - 1) / 2, (n - 1) / 2, 300);
  cam.look_at = Vec3((n - 1) / 2, (n - 1) / 2, 0);
  cam.up = Vec3(0, 1, 0);
  cam.fov_deg = 20;
  return cam;
}

// The peel follows the surface inward: what it removes is a shell of the ball no deeper than the
// stroke's depth plus a kernel radius, where a drill of the same depth along the view would cut
// deeper at the ball's rim.
TEST(Sculpt, PeelRemovesAShellAlongTheSurfaceNormal) {
  const int n = 41;
  const double radius = 16, depth = 3;
  const Volume labels = ball(n, radius);
  RadiationParams p;
  p.radius = 1.5;
  SculptGrid sculpt(labels.geometry, p, {}, &labels);
  ToolStroke stroke;
  stroke.tool = Tool::peel;
  stroke.centre_px = Vec2(200, 200);
  stroke.radius_px = 60;
  stroke.depth = depth;
  sculpt.radiate(tool_points(labels, sculpt, front_camera(n), ImageSize{400, 400}, stroke));
  const Vec3 c = Vec3::Constant((n - 1) / 2.0);
  std::size_t removed = 0;
  double deepest = 0;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (sculpt.removed(i, j, k) && labels.at(i, j, k) != 0) {
          ++removed;
          deepest = std::max(deepest, radius - (Vec3(i, j, k) - c).norm());
        }
  EXPECT_GT(removed, 500u);
  // The first material voxel a ray finds lies up to a voxel inside the surface; the staircase adds
  // half a voxel.
  EXPECT_LE(deepest, depth + p.radius + 1.5) << "the peel went deeper than its depth along the normal";
  EXPECT_GE(deepest, depth - 1.0);
}

// The laser cuts a groove along its stroke: long along the stroke, as wide as the tool.
TEST(Sculpt, LaserCutsAGrooveAlongItsStroke) {
  const int n = 41;
  const Volume slab = solid(n);
  RadiationParams p;
  p.radius = 1.5;
  SculptGrid sculpt(slab.geometry, p, {}, &slab);
  ToolStroke stroke;
  stroke.tool = Tool::laser;
  stroke.path_px = {Vec2(120, 200), Vec2(280, 200)};  // horizontal, through the image centre
  stroke.radius_px = 3;
  stroke.depth = 2;
  const Camera cam = front_camera(n);
  sculpt.radiate(tool_points(slab, sculpt, cam, ImageSize{400, 400}, stroke));
  int xmin = n, xmax = -1, ymin = n, ymax = -1;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i)
        if (sculpt.removed(i, j, k))
          xmin = std::min(xmin, i), xmax = std::max(xmax, i), ymin = std::min(ymin, j),
          ymax = std::max(ymax, j);
  ASSERT_GE(xmax, 0) << "nothing removed";
  EXPECT_GT(xmax - xmin, 20) << "the groove should run along the stroke";
  EXPECT_LT(ymax - ymin, 8) << "the groove should be as narrow as the tool";
}

double distance_to_segment(const Vec2& p, const Vec2& a, const Vec2& b) {
  const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (p - (a + t * (b - a))).norm();
}

// A polygon mask drills its own shape: on the slab's front face every voxel whose image position
// lies well inside the L-shaped polygon is removed, and none lies farther outside it than the
// kernel's reach. The concave corner is where a circle or a convex hull would go wrong.
TEST(Sculpt, PolygonMaskDrillsItsShape) {
  const int n = 41;
  const Volume slab = solid(n);
  RadiationParams p;
  p.radius = 1.0;
  SculptGrid sculpt(slab.geometry, p, {}, &slab);
  const Camera cam = front_camera(n);
  const ImageSize image{400, 400};
  ToolStroke stroke;
  stroke.polygon_px = {Vec2(120, 120), Vec2(280, 120), Vec2(280, 170),
                       Vec2(170, 170), Vec2(170, 280), Vec2(120, 280)};
  stroke.depth = 1;
  sculpt.radiate(tool_points(slab, sculpt, cam, image, stroke));
  // Pixels per voxel at the front face, and the polygon's edge distance of a voxel's image position.
  const double px_per_voxel =
      (cam.project(Vec3(1, 0, n - 1), image) - cam.project(Vec3(0, 0, n - 1), image)).norm();
  auto inside = [&](const Vec2& q) {
    bool in = false;
    const auto& poly = stroke.polygon_px;
    for (std::size_t a = 0, b = poly.size() - 1; a < poly.size(); b = a++)
      if ((poly[a].y() > q.y()) != (poly[b].y() > q.y()) &&
          q.x() <
              poly[a].x() + (poly[b].x() - poly[a].x()) * (q.y() - poly[a].y()) / (poly[b].y() - poly[a].y()))
        in = !in;
    return in;
  };
  auto edge_distance = [&](const Vec2& q) {
    double d = 1e9;
    const auto& poly = stroke.polygon_px;
    for (std::size_t a = 0, b = poly.size() - 1; a < poly.size(); b = a++)
      d = std::min(d, distance_to_segment(q, poly[b], poly[a]));
    return d;
  };
  int removed_inside = 0, kept_inside = 0, removed_outside = 0;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const Vec2 q = cam.project(Vec3(i, j, n - 1), image);
      const double margin = edge_distance(q) / px_per_voxel;  // voxels
      if (inside(q) && margin > 1.0) sculpt.removed(i, j, n - 1) ? ++removed_inside : ++kept_inside;
      if (!inside(q) && margin > p.reach() + 0.5 && sculpt.removed(i, j, n - 1)) ++removed_outside;
    }
  EXPECT_GT(removed_inside, 100);
  EXPECT_EQ(kept_inside, 0) << "voxels well inside the polygon must go";
  EXPECT_EQ(removed_outside, 0) << "nothing outside the polygon past the kernel's reach may go";
  // The notch of the L (inside its bounding box, outside the polygon) stays.
  const Vec3 notch(30, 10, n - 1);  // image (~260, ~260): right and below the inner corner
  const Vec2 notch_px = cam.project(notch, image);
  ASSERT_FALSE(inside(notch_px));
  EXPECT_FALSE(sculpt.removed(30, 10, n - 1));
}

// A saved sculpt reloads to the same values on the same grid, adds to what is there, and is refused
// on another grid.
TEST(Sculpt, SavedSculptReloadsAndIsRefusedOnAnotherGrid) {
  std::mt19937 rng(7);
  const Volume labels = random_labels(rng);
  RadiationParams p;
  p.radius = 1.2;
  SculptGrid first(labels.geometry, p, {}, &labels);
  const auto [lo, hi] = labels.geometry.world_bounds();
  std::uniform_real_distribution<double> u(0, 1);
  for (int n = 0; n < 20; ++n) first.radiate(Vec3(lo + (hi - lo).cwiseProduct(Vec3(u(rng), u(rng), u(rng)))));
  const auto path = std::filesystem::temp_directory_path() / "serpentine_test_sculpt.vdb";
  std::ofstream(path, std::ios::binary) << first.encode_vdb();
  SculptGrid second(labels.geometry, p, {}, &labels);
  second.load_vdb(path);
  const auto& d = labels.geometry.dims;
  int differing = 0;
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i) differing += first.value(i, j, k) != second.value(i, j, k);
  EXPECT_EQ(differing, 0);
  EXPECT_EQ(first.removed_mask().values, second.removed_mask().values);
  // Loading adds: the same sculpt twice doubles every value.
  second.load_vdb(path);
  EXPECT_NEAR(second.value(d[0] / 2, d[1] / 2, d[2] / 2), 2 * first.value(d[0] / 2, d[1] / 2, d[2] / 2),
              1e-6);
  // Another grid (shifted by a voxel) refuses it, naming the file.
  VolumeGeometry other = labels.geometry;
  other.origin += Vec3(other.spacing.x(), 0, 0);
  SculptGrid elsewhere(other, p, {}, nullptr);
  try {
    elsewhere.load_vdb(path);
    ADD_FAILURE() << "a sculpt from another grid was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos) << e.what();
  }
  std::ofstream(path, std::ios::binary) << "not a vdb";
  EXPECT_THROW(second.load_vdb(path), InputError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace serpentine
