// SPDX-License-Identifier: GPL-3.0-or-later
// The snaking curve: control points on their pixels, forced tangents, weights, sections, metrics.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "serpentine/core/error.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/frames.h"
#include "serpentine/curve/metrics.h"
#include "serpentine/curve/snaking_curve.h"

namespace serpentine {
namespace {

const Camera kCamera{};
const ImageSize kImage{1280, 960};

CurveParams params_3x4() {
  CurveParams p;
  p.box = {340, 180, 940, 780};
  p.rows = 3;
  p.cols = 4;
  p.start_px = {340, 180};
  p.end_px = {940, 780};
  return p;
}

TEST(SnakingCurve, ControlPointsProjectBackToTheirNodesPixels) {
  for (DepthSpacing spacing : {DepthSpacing::log, DepthSpacing::uniform}) {
    CurveParams p = params_3x4();
    p.spacing = spacing;
    p.moves = {{{1, 1}, {500, 520}}};
    const SnakingCurve c = build_snaking_curve(p, kCamera, kImage, {1});
    ASSERT_EQ(c.control_node.size(), c.nurbs.control_points.size());
    for (std::size_t i = 0; i < c.control_node.size(); ++i) {
      if (c.control_node[i] < 0) continue;  // a cap's straight stretch (docs/curve.md)
      const Vec2 px = kCamera.project(c.nurbs.control_points[i], kImage);
      EXPECT_LT((px - c.pixels[std::size_t(c.control_node[i])]).norm(), 1e-6);
      EXPECT_NEAR(kCamera.view_depth(c.nurbs.control_points[i]),
                  c.depths[std::size_t(c.control_node[i])] + p.depth_offset, 1e-9);
    }
    // The moved node sits where it was moved to.
    for (std::size_t i = 0; i < c.path.nodes.size(); ++i)
      if (c.path.nodes[i] == Cell{1, 1}) {
        EXPECT_EQ(c.pixels[i], Vec2(500, 520));
      }
  }
}

TEST(SnakingCurve, InjectedControlPointsForceTheTangents) {
  CurveParams p = params_3x4();
  p.start_tangent = Vec3(0, -1, 0.5);
  p.end_tangent = Vec3(1, 0, 0);
  const SnakingCurve c = build_snaking_curve(p, kCamera, kImage, {1});
  EXPECT_EQ(c.nurbs.control_points.size(), c.path.nodes.size() + 2);
  EXPECT_EQ(c.control_node[1], -1);
  EXPECT_EQ(c.control_node[c.control_node.size() - 2], -1);
  const Vec3 t0 = c.nurbs.derivatives(c.nurbs.u_min(), 1)[1].normalized();
  const Vec3 t1 = c.nurbs.derivatives(c.nurbs.u_max(), 1)[1].normalized();
  EXPECT_NEAR(t0.dot(p.start_tangent->normalized()), 1, 1e-12);
  EXPECT_NEAR(t1.dot(p.end_tangent->normalized()), 1, 1e-12);
  // The curve still starts and ends on the first and last nodes.
  EXPECT_LT((c.nurbs.point(c.nurbs.u_min()) - c.node_points.front()).norm(), 1e-9);
  EXPECT_LT((c.nurbs.point(c.nurbs.u_max()) - c.node_points.back()).norm(), 1e-9);
}

TEST(SnakingCurve, WeightsAt135DegreeTurnsAndOverrides) {
  CurveParams p;
  p.box = {0, 0, 800, 800};
  p.rows = p.cols = 4;
  p.start_px = {0, 0};
  p.end_px = {800, 800};  // an even grid corner to corner needs diagonal steps
  p.weights = {{{0, 1}, 5.0}};
  const SnakingCurve c = build_snaking_curve(p, kCamera, kImage, {1});
  int n135 = 0;
  for (std::size_t i = 0; i < c.path.nodes.size(); ++i) {
    double want = 1;
    if (i > 0 && i + 1 < c.path.nodes.size() && turns_135(c.path.nodes, i)) want = 0.75, ++n135;
    if (c.path.nodes[i] == Cell{0, 1}) want = 5;
    EXPECT_EQ(c.nurbs.weights[i], want) << "node " << i;
  }
  EXPECT_GT(n135, 0) << "this path was expected to turn by 135 degrees somewhere";
}

TEST(SnakingCurve, TurnsOf135AreClassifiedInGridTerms) {
  EXPECT_TRUE(turns_135({{0, 0}, {0, 1}, {1, 0}}, 1));   // east, then south-west
  EXPECT_FALSE(turns_135({{0, 0}, {0, 1}, {1, 1}}, 1));  // a right angle
  EXPECT_FALSE(turns_135({{0, 0}, {1, 1}, {2, 1}}, 1));  // 45 degrees
}

TEST(SnakingCurve, SectionsSplitByNormalizedArcLength) {
  CurveParams thesis = params_3x4();
  thesis.cap_facing = false;
  const SnakingCurve c = build_snaking_curve(thesis, kCamera, kImage, {1, 1, 2});
  ASSERT_EQ(c.sections.size(), 3u);
  EXPECT_DOUBLE_EQ(c.sections[0].start, 0);
  EXPECT_DOUBLE_EQ(c.sections[0].end, 0.25);
  EXPECT_DOUBLE_EQ(c.sections[1].start, 0.25);
  EXPECT_DOUBLE_EQ(c.sections[1].end, 0.5);
  EXPECT_DOUBLE_EQ(c.sections[2].end, 1);
  // Caps turned toward the eye keep the lengths to 0.1% of the curve.
  const SnakingCurve turned = build_snaking_curve(params_3x4(), kCamera, kImage, {1, 1, 2});
  EXPECT_NEAR(turned.sections[0].end, 0.25, 1e-3);
  EXPECT_DOUBLE_EQ(turned.sections[1].start, turned.sections[0].end);
  EXPECT_NEAR(turned.sections[1].end, 0.5, 1e-3);
  EXPECT_DOUBLE_EQ(turned.sections[2].end, 1);
  EXPECT_THROW(build_snaking_curve(params_3x4(), kCamera, kImage, {1, 0}), InputError);
}

TEST(SnakingCurve, FramesAlongTheCurveAreOrthonormal) {
  const SnakingCurve c = build_snaking_curve(params_3x4(), kCamera, kImage, {1});
  const ArcLength arc(c.nurbs);
  const std::vector<Frame> f = curve_frames(c.nurbs, arc, 500, kCamera.true_up());
  for (const Frame& fr : f) {
    EXPECT_NEAR(fr.normal.norm(), 1, 1e-12);
    EXPECT_NEAR(fr.tangent.dot(fr.normal), 0, 1e-12);
  }
  EXPECT_NEAR(f.back().s, arc.total(), 1e-9);
}

TEST(SnakingCurve, BadParametersNameTheirField) {
  CurveParams p = params_3x4();
  p.moves = {{{0, 0}, {1, 1}}, {{5, 5}, {1, 1}}};
  try {
    build_snaking_curve(p, kCamera, kImage, {1});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "move[1].node");
  }
  p = params_3x4();
  p.exclude = {{0, 0}};  // the start node
  try {
    build_snaking_curve(p, kCamera, kImage, {1});
    FAIL();
  } catch (const InfeasibleError& e) {
    EXPECT_EQ(e.field(), "start");
  }
}

TEST(Metrics, AnSCurveSnakesAndSweepsTheBox) {
  const SnakingCurve c = build_snaking_curve(params_3x4(), kCamera, kImage, {1, 1});
  const CurveMetrics m = measure_curve(c, kCamera, kImage);
  EXPECT_EQ(m.switchbacks, 2);
  EXPECT_EQ(m.sweep_axis, "x");
  EXPECT_TRUE(m.snakes);
  EXPECT_DOUBLE_EQ(m.cells_visited, 1.0);
  EXPECT_TRUE(m.node_depths_decreasing);
  EXPECT_LT(m.max_reprojection_error_px, 1e-6);
  EXPECT_EQ(m.cap_view_angle_deg.size(), 2u);
  EXPECT_GT(m.toward_viewer, 0.5);
  EXPECT_GT(m.box_covered, 0.5);
}

TEST(Metrics, AnExcludedCornerCountsAgainstTheSweepAndAUTurnIsNoSnake) {
  CurveParams p;
  p.box = {240, 240, 1040, 720};
  p.rows = 2;
  p.cols = 3;
  p.start_px = {240, 240};
  p.end_px = {1040, 240};
  p.exclude = {{1, 2}};
  const SnakingCurve c = build_snaking_curve(p, kCamera, kImage, {1});
  const CurveMetrics m = measure_curve(c, kCamera, kImage);
  EXPECT_DOUBLE_EQ(m.cells_visited, 5.0 / 6.0);
  EXPECT_EQ(m.switchbacks, 1);
  EXPECT_FALSE(m.snakes);
}

TEST(Metrics, ACurveHeadingStraightAtTheCameraIsAllTowardTheViewer) {
  // One column of nodes on the image centre line, depths decreasing: every tangent points at the eye.
  CurveParams p;
  p.box = {630, 470, 650, 490};
  p.rows = 1;
  p.cols = 2;
  p.start_px = {630, 480};
  p.end_px = {650, 480};
  p.moves = {{{0, 0}, {640, 480}}, {{0, 1}, {640, 480}}};
  p.degree = 1;
  const SnakingCurve c = build_snaking_curve(p, kCamera, kImage, {1});
  const CurveMetrics m = measure_curve(c, kCamera, kImage);
  EXPECT_DOUBLE_EQ(m.toward_viewer, 1.0);
  EXPECT_NEAR(m.cap_view_angle_deg[0], 0, 1e-6);
}

}  // namespace
}  // namespace serpentine
