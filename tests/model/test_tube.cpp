// SPDX-License-Identifier: GPL-3.0-or-later
// Tubes against analytic shapes (a straight tube is a prism, a bent one obeys Pappus), topology,
// caps, layers, and the clearance check on curves built to fold and to touch.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <string>

#include "serpentine/core/error.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/model/assembly.h"
#include "serpentine/model/tube.h"

namespace serpentine {
namespace {

NurbsCurve straight(double length) {
  NurbsCurve c;
  c.degree = 1;
  c.control_points = {{0, 0, 0}, {length, 0, 0}};
  c.weights = {1, 1};
  c.knots = {0, 0, 1, 1};
  return c;
}

/// A planar arc of `radius` through `turns` quarter turns (exact rational quadratic, one quarter per span).
NurbsCurve arc(double radius, int quarters) {
  NurbsCurve c;
  c.degree = 2;
  const double w = std::sqrt(0.5);
  for (int q = 0; q < quarters; ++q) {
    const double a0 = q * kPi / 2, a1 = a0 + kPi / 2;
    if (q == 0)
      c.control_points.emplace_back(radius * std::cos(a0), radius * std::sin(a0), 0), c.weights.push_back(1);
    const Vec3 p0(std::cos(a0), std::sin(a0), 0), p1(std::cos(a1), std::sin(a1), 0);
    c.control_points.push_back(radius * (p0 + p1));
    c.weights.push_back(w);
    c.control_points.push_back(radius * p1);
    c.weights.push_back(1);
  }
  c.knots = {0, 0, 0};
  for (int q = 1; q < quarters; ++q)
    c.knots.insert(c.knots.end(), {double(q) / quarters, double(q) / quarters});
  c.knots.insert(c.knots.end(), {1, 1, 1});
  return c;
}

TubeSection section(double s0, double s1, std::vector<double> radii, double scale = 1, double tilt = 0) {
  TubeSection t;
  t.s0 = s0, t.s1 = s1;
  t.radii = std::move(radii);
  for (std::size_t i = 0; i < t.radii.size(); ++i) {
    t.names.push_back("layer" + std::to_string(i));
    Material m;
    m.name = "m" + std::to_string(i);
    m.roughness = 0.5;
    t.materials.push_back(m);
  }
  t.cap_scale = scale, t.cap_tilt_deg = tilt;
  return t;
}

double polygon_area(double r, int n) { return 0.5 * n * r * r * std::sin(2 * kPi / n); }

const Vec3 kEye(50, 0, 500);

TEST(Tube, AStraightSolidTubeIsAPrism) {
  TubeOptions o;
  o.segments = 32;
  const auto parts = build_tube(straight(100), kEye, {section(0, 100, {5})}, o);
  ASSERT_EQ(parts.size(), 1u);
  const TriangleMesh& m = parts[0].mesh;
  EXPECT_NEAR(signed_volume(m), polygon_area(5, 32) * 100, 1e-9 * 2500);
  const MeshTopology t = inspect_topology(m, 1e-9);
  EXPECT_TRUE(t.watertight());
  EXPECT_EQ(t.euler_characteristic(), 2);  // a sphere's topology
  const auto [lo, hi] = bounds(m);
  EXPECT_NEAR(lo.x(), 0, 1e-12);
  EXPECT_NEAR(hi.x(), 100, 1e-12);
  EXPECT_NEAR(hi.y(), 5, 1e-12);
  // Wall normals are radial and unit.
  for (std::size_t i = 0; i < m.positions.size(); ++i) {
    EXPECT_NEAR(m.normals[i].norm(), 1, 1e-12);
    const Vec3 radial(0, m.positions[i].y(), m.positions[i].z());
    if (m.positions[i].x() > 1e-9 && m.positions[i].x() < 100 - 1e-9) {
      EXPECT_GT(m.normals[i].dot(radial.normalized()), 0.999);
    }
  }
}

TEST(Tube, APipeLayerIsATorusWithTheAnnulusVolume) {
  TubeOptions o;
  o.segments = 24;
  const auto parts = build_tube(straight(80), kEye, {section(0, 80, {6, 4, 1.5})}, o);
  ASSERT_EQ(parts.size(), 3u);
  EXPECT_EQ(parts[0].name, "section_1/layer0");
  const double want[3] = {polygon_area(6, 24) - polygon_area(4, 24),
                          polygon_area(4, 24) - polygon_area(1.5, 24), polygon_area(1.5, 24)};
  for (int i = 0; i < 3; ++i) {
    const MeshTopology t = inspect_topology(parts[std::size_t(i)].mesh, 1e-9);
    EXPECT_TRUE(t.watertight()) << i;
    EXPECT_EQ(t.euler_characteristic(), i < 2 ? 0 : 2) << i;
    EXPECT_NEAR(signed_volume(parts[std::size_t(i)].mesh), want[i] * 80, 1e-9 * 80 * 36) << i;
  }
}

TEST(Tube, ABentTubeObeysPappus) {
  // Half a circle of radius 60, tube radius 5: volume = cross-section area x centre-line length.
  const NurbsCurve c = arc(60, 2);
  const double length = ArcLength(c).total();
  ASSERT_NEAR(length, 60 * kPi, 1e-8);
  TubeOptions o;
  o.segments = 48;
  o.max_turn_deg = 1;
  const auto parts = build_tube(c, kEye, {section(0, length, {5})}, o);
  EXPECT_NEAR(signed_volume(parts[0].mesh), polygon_area(5, 48) * length,
              2e-3 * polygon_area(5, 48) * length);
  EXPECT_TRUE(inspect_topology(parts[0].mesh, 1e-9).watertight());
}

TEST(Tube, CapsFlareAndTiltTowardTheEye) {
  const NurbsCurve c = straight(200);
  const Vec3 eye(200, 0, 400);  // in front of the end, off to the side of the tangent (+x)
  const auto parts = build_tube(c, eye, {section(0, 200, {5}, 1.6, 25)});
  const TriangleMesh& m = parts[0].mesh;
  // The end face is the last triangles; its normal is the tangent turned 25 degrees toward the eye.
  const auto& tri = m.triangles.back();
  const Vec3 n = (m.positions[std::size_t(tri[1])] - m.positions[std::size_t(tri[0])])
                     .cross(m.positions[std::size_t(tri[2])] - m.positions[std::size_t(tri[0])])
                     .normalized();
  EXPECT_NEAR(rad_to_deg(std::acos(n.dot(Vec3::UnitX()))), 25, 1e-6);
  EXPECT_GT(n.z(), 0);  // toward the eye
  // The cap is 1.6 times the tube's radius: the farthest vertex from the axis.
  double max_r = 0;
  for (const Vec3& p : m.positions) max_r = std::max(max_r, std::hypot(p.y(), p.z()));
  EXPECT_NEAR(max_r / 5, 1.6, 1e-3 / 5 + 0.25 * 5 * std::sin(deg_to_rad(25)) / 5);
  EXPECT_TRUE(inspect_topology(m, 1e-9).watertight());
  EXPECT_GT(signed_volume(m), polygon_area(5, 48) * 200);
}

TEST(Tube, ClearanceCatchesFoldsAndTouchingRows) {
  const NurbsCurve bend = arc(10, 2);  // radius of curvature 10
  const double len = ArcLength(bend).total();
  const ClearanceReport thin = check_clearance(bend, {section(0, len, {4})});
  EXPECT_TRUE(thin.clear()) << thin.describe();
  EXPECT_NEAR(thin.min_curvature_ratio, 10.0 / 4, 1e-3);
  const ClearanceReport fat = check_clearance(bend, {section(0, len, {12})});
  EXPECT_LT(fat.min_curvature_ratio, 1);
  EXPECT_FALSE(fat.clear());
  EXPECT_NE(fat.describe().find("fold"), std::string::npos);
  EXPECT_LT(fat.shrink_factor, 10.0 / 12);
  // Two parallel runs 30 apart joined by a wide loop: radius 16 tubes touch across the gap.
  NurbsCurve u;
  u.degree = 3;
  u.control_points = {{0, 0, 0}, {200, 0, 0}, {260, 0, 0}, {260, 30, 0}, {200, 30, 0}, {0, 30, 0}};
  u.weights.assign(6, 1);
  u.knots = clamped_uniform_knots(6, 3);
  const double ul = ArcLength(u).total();
  const ClearanceReport touch = check_clearance(u, {section(0, ul, {16})});
  EXPECT_LT(touch.min_gap_ratio, 1);
  EXPECT_NE(touch.describe().find("touch"), std::string::npos);
  const ClearanceReport apart = check_clearance(u, {section(0, ul, {8})});
  EXPECT_GE(apart.min_gap_ratio, 1) << apart.describe();
}

TEST(Tube, RejectsInconsistentSections) {
  EXPECT_THROW(build_tube(straight(10), kEye, {section(0, 10, {3, 4})}), std::invalid_argument);
  EXPECT_THROW(build_tube(straight(10), kEye, {section(5, 5, {3})}), std::invalid_argument);
}

/// A 3x4 snake with three layers scaled by `thickness`; with `flat`, a nearly planar curve whose rows
/// are about 80 mm apart in space (otherwise the depth change keeps them 200 mm apart).
Scene coax_scene(OverlapPolicy on_overlap, double thickness, bool flat = false) {
  Scene s = parse_scene(
      R"({"curve": {"box": [260, 160, 1020, 800], "grid": [3, 4], "start": [260, 160], "end": [1020, 800],
      "depth": {"spacing": "uniform", "change": 700, "offset": 130}},
    "layers": [{"name": "jacket", "radius": 7.5}, {"name": "shield", "radius": 6.6}, {"name": "core", "radius": 3}],
    "sections": [{"length": 1}, {"length": 1}, {"length": 1}, {"length": 1, "strip": 0}]})",
      "coax.json");
  for (LayerParams& l : s.layers) l.radius *= thickness;
  if (flat) s.curve.depth_change = 20, s.curve.depth_offset = 500;
  s.tube.on_overlap = on_overlap;
  return s;
}

TEST(TubeAssembly, LayersAreStrippedOnePerSection) {
  const Scene s = coax_scene(OverlapPolicy::fail, 1);
  const TubeAssembly t = make_tube_assembly(s, make_scene_curve(s));
  std::vector<std::string> names;
  for (const Part& p : t.assembly.parts) names.push_back(p.name);
  const std::vector<std::string> want{"section_1/jacket", "section_1/shield", "section_1/core",
                                      "section_2/shield", "section_2/core",   "section_3/core",
                                      "section_4/jacket", "section_4/shield", "section_4/core"};
  EXPECT_EQ(names, want);
  for (const Part& p : t.assembly.parts) {
    EXPECT_TRUE(inspect_topology(p.mesh, 1e-6).watertight()) << p.name;
    EXPECT_GT(signed_volume(p.mesh), 0) << p.name;
  }
  ASSERT_EQ(t.assembly.lines.size(), 1u);
  EXPECT_EQ(t.shrink_factor, 1);
}

TEST(TubeAssembly, OverlapPolicyFailsShrinksOrWarns) {
  EXPECT_THROW(make_tube_assembly(coax_scene(OverlapPolicy::fail, 8, true),
                                  make_scene_curve(coax_scene(OverlapPolicy::fail, 8, true))),
               InputError);
  const Scene shrink = coax_scene(OverlapPolicy::shrink, 8, true);
  const TubeAssembly t = make_tube_assembly(shrink, make_scene_curve(shrink));
  EXPECT_LT(t.shrink_factor, 1);
  EXPECT_TRUE(t.clearance.clear()) << t.clearance.describe();
  EXPECT_NEAR(t.sections[0].radii[0], 7.5 * 8 * t.shrink_factor, 1e-9);
  // Rows that overlap on screen but lie 200 mm apart in depth do not touch: the check is in space.
  EXPECT_NO_THROW(make_tube_assembly(coax_scene(OverlapPolicy::fail, 8),
                                     make_scene_curve(coax_scene(OverlapPolicy::fail, 8))));
  const Scene warn = coax_scene(OverlapPolicy::warn, 8, true);
  const TubeAssembly w = make_tube_assembly(warn, make_scene_curve(warn));
  EXPECT_FALSE(w.clearance.clear());
  EXPECT_EQ(w.shrink_factor, 1);
}

// Turning the caps toward the eye (docs/curve.md, "Caps that face the eye") never makes tubes fold
// or touch that were clear on the thesis's curve: on random grids, depths and tube radii, the tube
// stage's own clearance check, not the curve's, has the last word.
TEST(TubeAssembly, CapsTurnedTowardTheEyeKeepTheTubesClear) {
  std::mt19937 rng(17);
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  int clear = 0, turned = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const int rows = std::uniform_int_distribution<int>(2, 4)(rng),
              cols = std::uniform_int_distribution<int>(2, 5)(rng);
    const int sections = std::uniform_int_distribution<int>(1, 4)(rng);
    std::string json = R"({"curve": {"box": [200, 150, 1080, 810], "grid": [)" + std::to_string(rows) + ", " +
                       std::to_string(cols) +
                       R"(], "start": [200, 150], "end": [1080, 810], "depth": {"spacing": ")" +
                       (trial % 2 ? "log" : "uniform") + R"(", "change": )" + std::to_string(uni(300, 900)) +
                       R"(, "offset": )" + std::to_string(uni(100, 200)) + R"(}}, "sections": [)";
    for (int k = 0; k < sections; ++k)
      json += std::string(k ? ", " : "") + R"({"radius": )" + std::to_string(uni(4, 18)) + "}";
    json += R"(], "tube": {"segments": 12, "on_overlap": "warn"}})";
    Scene s = parse_scene(json, "random.json");
    SCOPED_TRACE(json);
    Scene thesis = s;
    thesis.curve.cap_facing = false;
    const TubeAssembly before = make_tube_assembly(thesis, make_scene_curve(thesis));
    if (!before.clearance.clear()) continue;
    ++clear;
    const SnakingCurve curve = make_scene_curve(s);
    const TubeAssembly after = make_tube_assembly(s, curve);
    EXPECT_TRUE(after.clearance.clear()) << after.clearance.describe();
    for (const CapAim& c : curve.caps) turned += c.turned;
  }
  EXPECT_GT(clear, 12);      // most random scenes are clear on the thesis's curve
  EXPECT_GT(turned, clear);  // and most of their caps are turned
}

}  // namespace
}  // namespace serpentine
