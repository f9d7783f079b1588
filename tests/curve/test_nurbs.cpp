// SPDX-License-Identifier: GPL-3.0-or-later
// NURBS evaluation against independent truths: the exact rational quarter circle, partition of
// unity, finite differences, and knot insertion.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "serpentine/core/error.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/nurbs.h"

namespace serpentine {
namespace {

NurbsCurve quarter_circle() {
  NurbsCurve c;
  c.degree = 2;
  c.control_points = {{1, 0, 0}, {1, 1, 0}, {0, 1, 0}};
  c.weights = {1, std::sqrt(2.0) / 2, 1};
  c.knots = {0, 0, 0, 1, 1, 1};
  return c;
}

NurbsCurve random_curve(std::mt19937& rng, int degree, int count) {
  std::uniform_real_distribution<double> coord(-100, 100), weight(0.3, 3);
  NurbsCurve c;
  c.degree = degree;
  for (int i = 0; i < count; ++i) {
    c.control_points.emplace_back(coord(rng), coord(rng), coord(rng));
    c.weights.push_back(weight(rng));
  }
  c.knots = clamped_uniform_knots(count, degree);
  return c;
}

TEST(Nurbs, QuarterCircleIsExact) {
  const NurbsCurve c = quarter_circle();
  for (int i = 0; i <= 100; ++i) {
    const Vec3 p = c.point(i / 100.0);
    EXPECT_NEAR(p.norm(), 1.0, 1e-14) << "u=" << i / 100.0;
    EXPECT_NEAR(p.z(), 0.0, 1e-15);
  }
  EXPECT_NEAR((c.point(0) - Vec3(1, 0, 0)).norm(), 0, 1e-15);
  EXPECT_NEAR((c.point(1) - Vec3(0, 1, 0)).norm(), 0, 1e-15);
  // The parameter midpoint of this symmetric arc is at 45 degrees.
  EXPECT_NEAR(c.point(0.5).x(), std::sqrt(0.5), 1e-14);
  // Its length is pi/2.
  EXPECT_NEAR(ArcLength(c).total(), M_PI / 2, 1e-10);
}

TEST(Nurbs, BasisIsAPartitionOfUnity) {
  std::mt19937 rng(1);
  for (int degree = 1; degree <= 5; ++degree) {
    const NurbsCurve c = random_curve(rng, degree, degree + 5);
    for (int i = 0; i <= 200; ++i) {
      const std::vector<double> b = c.basis(i / 200.0);
      double sum = 0;
      for (double v : b) {
        EXPECT_GE(v, -1e-15);
        sum += v;
      }
      EXPECT_NEAR(sum, 1.0, 1e-13);
    }
  }
}

TEST(Nurbs, DerivativesMatchFiniteDifferences) {
  std::mt19937 rng(2);
  const double h = 1e-5;
  for (int degree = 2; degree <= 4; ++degree) {
    const NurbsCurve c = random_curve(rng, degree, 9);
    for (int i = 1; i < 50; ++i) {
      const double u = i / 50.0 + 0.003;  // off the knots, where derivatives are smooth
      const auto d = c.derivatives(u, 2);
      const Vec3 fd1 = (c.point(u + h) - c.point(u - h)) / (2 * h);
      const Vec3 fd2 = (c.point(u + h) - 2 * c.point(u) + c.point(u - h)) / (h * h);
      EXPECT_LT((d[1] - fd1).norm(), 1e-5 * (1 + d[1].norm())) << "u=" << u;
      EXPECT_LT((d[2] - fd2).norm(), 1e-2 * (1 + d[2].norm())) << "u=" << u;
    }
  }
}

TEST(Nurbs, KnotInsertionLeavesTheCurveUnchanged) {
  std::mt19937 rng(3);
  for (int degree = 1; degree <= 4; ++degree) {
    const NurbsCurve c = random_curve(rng, degree, 8);
    NurbsCurve refined = insert_knot(c, 0.37);
    refined = insert_knot(refined, 0.37);
    refined = insert_knot(refined, 0.81);
    EXPECT_EQ(refined.control_points.size(), c.control_points.size() + 3);
    EXPECT_NO_THROW(refined.validate());
    for (int i = 0; i <= 300; ++i) {
      const double u = i / 300.0;
      EXPECT_LT((refined.point(u) - c.point(u)).norm(), 1e-10) << "degree " << degree << " u=" << u;
    }
  }
}

TEST(Nurbs, ValidateRejectsInconsistentCurves) {
  NurbsCurve c = quarter_circle();
  c.weights[1] = 0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = quarter_circle();
  c.knots = {0, 0, 1, 0.5, 1, 1};
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = quarter_circle();
  c.knots.pop_back();
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

TEST(ArcLength, InverseAndUniformSteps) {
  std::mt19937 rng(4);
  const NurbsCurve c = random_curve(rng, 3, 10);
  const ArcLength arc(c);
  // Against a dense polyline.
  double poly = 0;
  Vec3 prev = c.point(0);
  for (int i = 1; i <= 200000; ++i) {
    const Vec3 p = c.point(i / 200000.0);
    poly += (p - prev).norm();
    prev = p;
  }
  EXPECT_NEAR(arc.total(), poly, 1e-6 * poly);
  for (int i = 0; i <= 20; ++i) {
    const double s = arc.total() * i / 20;
    EXPECT_NEAR(arc.length_at(arc.param_at(s)), s, 1e-9 * arc.total());
  }
}

}  // namespace
}  // namespace serpentine
