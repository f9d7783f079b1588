// SPDX-License-Identifier: GPL-3.0-or-later
// Caps that face the eye (docs/curve.md, "Caps that face the eye"): on random grids, boxes, depths
// and sections every cap's tangent is within the limit, measured by finite differences of the curve's
// own points, while the thesis's criteria stay as they were.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/metrics.h"
#include "serpentine/curve/snaking_curve.h"

namespace serpentine {
namespace {

const Camera kCamera{};
const ImageSize kImage{1280, 960};

/// The angle, degrees, between the curve's direction at arc length `s` (a central difference of two
/// points of the curve, not its derivative) and the direction to the eye.
double facing_by_difference(const NurbsCurve& c, const ArcLength& arc, double s) {
  const double h = 1e-4 * arc.total();
  const double a = std::max(0.0, s - h), b = std::min(arc.total(), s + h);
  const Vec3 t = (c.point(arc.param_at(b)) - c.point(arc.param_at(a))).normalized();
  const Vec3 e = (kCamera.position - c.point(arc.param_at(s))).normalized();
  return rad_to_deg(std::acos(std::clamp(t.dot(e), -1.0, 1.0)));
}

/// The smallest view depth over the curve.
double nearest_depth(const NurbsCurve& c) {
  const ArcLength arc(c);
  double z = std::numeric_limits<double>::infinity();
  for (double u : arc.uniform_params(4000)) z = std::min(z, kCamera.view_depth(c.point(u)));
  return z;
}

struct Case {
  CurveParams params;
  std::vector<double> sections;
};

Case random_case(std::mt19937& rng) {
  auto uni = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  auto integer = [&](int a, int b) { return std::uniform_int_distribution<int>(a, b)(rng); };
  Case k;
  CurveParams& p = k.params;
  const double x0 = uni(100, 400), y0 = uni(80, 300);
  p.box = {x0, y0, x0 + uni(400, 1280 - 100 - x0), y0 + uni(300, 960 - 80 - y0)};
  p.rows = integer(2, 5), p.cols = integer(2, 5);
  // Corner to opposite corner: a Hamiltonian path exists on every grid.
  p.start_px = {p.box.x0, p.box.y0};
  p.end_px = {p.box.x1, p.box.y1};
  p.spacing = integer(0, 1) ? DepthSpacing::log : DepthSpacing::uniform;
  p.depth_change = uni(400, 900);
  p.depth_offset = uni(80, 250);
  for (int s = integer(1, 4); s > 0; --s) {
    k.sections.push_back(uni(0.5, 1.5));
    p.cap_radius.push_back(uni(3, 10));
    p.cap_tilt_deg.push_back(uni(0, 40));
  }
  return k;
}

TEST(CapFacing, EveryCapOfRandomScenesFacesTheEyeAndTheThesissCriteriaHold) {
  std::mt19937 rng(20261218);
  int caps = 0, caps_before = 0, total = 0, shorts = 0;
  for (int trial = 0; trial < 60; ++trial) {
    Case k = random_case(rng);
    SCOPED_TRACE(::testing::Message() << "trial " << trial << ": " << k.params.rows << "x" << k.params.cols
                                      << ", " << k.sections.size() << " sections");
    CurveParams thesis = k.params;
    thesis.cap_facing = false;
    const SnakingCurve before = build_snaking_curve(thesis, kCamera, kImage, k.sections);
    const SnakingCurve after = build_snaking_curve(k.params, kCamera, kImage, k.sections);
    const CurveMetrics mb = measure_curve(before, kCamera, kImage),
                       ma = measure_curve(after, kCamera, kImage);
    const ArcLength arc(after.nurbs);
    ASSERT_EQ(after.sections.size(), k.sections.size());
    for (std::size_t s = 0; s < after.sections.size(); ++s) {
      const double angle = facing_by_difference(after.nurbs, arc, after.sections[s].end * arc.total());
      EXPECT_LE(angle, k.params.cap_facing_deg) << "cap " << s;
      EXPECT_NEAR(angle, ma.cap_view_angle_deg[s], 0.5);
      EXPECT_LE(ma.cap_face_deg[s], kCapFaceLimitDeg);
      EXPECT_TRUE(after.caps[s].why_not.empty()) << after.caps[s].why_not;
      // The section keeps its length: its end stays within 3% of the curve of where it was asked for.
      EXPECT_LT(std::abs(after.caps[s].moved), 0.03)
          << "cap " << s << " short " << after.caps[s].short_of_depth << " half "
          << after.caps[s].half_length;
      // The turn is gentler than the cap is thick, or than the thesis's curve bends anyway.
      if (after.caps[s].turned) {
        EXPECT_GE(after.caps[s].bend_radius, std::min(k.params.cap_radius[s], mb.min_radius_of_curvature))
            << "cap " << s << " thesis " << mb.min_radius_of_curvature << " half "
            << after.caps[s].half_length << " moved " << after.caps[s].moved;
      }
      caps += ma.cap_faces[s];
      shorts += after.caps[s].short_of_depth;
      ++total;
      caps_before += mb.cap_faces[s];
    }
    // What must not get worse: as many switchbacks (straight stretches follow the path more closely), the
    // box's coverage within 10%, the nodes on their pixels, the node depths decreasing, and nothing nearer
    // the eye than the offset.
    EXPECT_GE(ma.switchbacks, mb.switchbacks);
    EXPECT_NEAR(ma.box_covered, mb.box_covered, 0.1 * mb.box_covered);
    EXPECT_LE(ma.max_reprojection_error_px, mb.max_reprojection_error_px + 1e-6);
    EXPECT_TRUE(ma.node_depths_decreasing);
    EXPECT_GE(nearest_depth(after.nurbs), k.params.depth_offset * (1 - 1e-9));
  }
  // Every cap faces the eye; the thesis's curve, on the same scenes, leaves many facing away (the
  // test can tell), and no scene was short of depth.
  EXPECT_EQ(caps, total);
  EXPECT_LT(caps_before, 0.7 * total);
  EXPECT_EQ(shorts, 0);
}

TEST(CapFacing, TheScenesEndTangentWinsAndTheCapSaysWhy) {
  CurveParams p;
  p.box = {340, 180, 940, 780};
  p.rows = 3, p.cols = 4;
  p.start_px = {340, 180}, p.end_px = {940, 780};
  p.end_tangent = Vec3(1, 0, 0);  // across the view: the end cap is seen edge-on
  const SnakingCurve c = build_snaking_curve(p, kCamera, kImage, {1, 1});
  const CurveMetrics m = measure_curve(c, kCamera, kImage);
  EXPECT_TRUE(m.cap_faces[0]);
  EXPECT_FALSE(m.cap_faces[1]);
  EXPECT_EQ(c.caps[1].why_not, "curve.end_tangent fixes the end's direction");
  const Vec3 end = c.nurbs.derivatives(c.nurbs.u_max(), 1)[1].normalized();
  EXPECT_NEAR(end.dot(Vec3(1, 0, 0)), 1, 1e-9);
}

TEST(CapFacing, OffKeepsTheThesissCurve) {
  CurveParams p;
  p.box = {340, 180, 940, 780};
  p.rows = 3, p.cols = 4;
  p.start_px = {340, 180}, p.end_px = {940, 780};
  p.cap_facing = false;
  const SnakingCurve c = build_snaking_curve(p, kCamera, kImage, {1, 1});
  EXPECT_EQ(c.nurbs.control_points.size(), c.path.nodes.size());
  EXPECT_NEAR(c.sections[0].end, 0.5, 1e-12);
  for (const CapAim& cap : c.caps) EXPECT_FALSE(cap.turned);
  // The log spacing's last nodes lie almost in one plane: the end cap is seen edge-on, and says why.
  const CurveMetrics m = measure_curve(c, kCamera, kImage);
  EXPECT_FALSE(m.cap_faces[1]);
  EXPECT_EQ(c.caps[1].why_not, "curve.cap_facing is false");
}

TEST(CapFacing, TurnsThatWouldFoldForWantOfDepthAreNotMade) {
  CurveParams p;
  p.box = {340, 180, 940, 780};
  p.rows = 3, p.cols = 4;
  p.start_px = {340, 180}, p.end_px = {940, 780};
  p.spacing = DepthSpacing::uniform;
  p.depth_change = 20;  // four caps of radius 30 cannot turn within 20 units of depth
  p.cap_radius = {30, 30, 30, 30};
  const SnakingCurve c = build_snaking_curve(p, kCamera, kImage, {1, 1, 1, 1});
  // None is turned (each would fold its cap); those that face away say why.
  const CurveMetrics m = measure_curve(c, kCamera, kImage);
  for (std::size_t k = 0; k < c.caps.size(); ++k) {
    EXPECT_TRUE(c.caps[k].short_of_depth);
    EXPECT_FALSE(c.caps[k].turned);
    if (!m.cap_faces[k]) {
      EXPECT_EQ(c.caps[k].why_not.rfind("turning it toward the eye would bend the curve", 0), 0u)
          << c.caps[k].why_not;
    }
  }
}

}  // namespace
}  // namespace serpentine
