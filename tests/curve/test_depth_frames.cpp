// SPDX-License-Identifier: GPL-3.0-or-later
// Depth spacing (eq. 3.1, 3.2), reverse projection, and rotation-minimizing frames on a helix.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>

#include "serpentine/core/error.h"
#include "serpentine/curve/depth.h"
#include "serpentine/curve/frames.h"

namespace serpentine {
namespace {

TEST(Depth, LogarithmicSpacingFollowsEquation31) {
  const int n = 12;
  const double change = 500;
  const std::vector<double> d = depth_spacing(n, DepthSpacing::log, change);
  const double b = std::pow(change, 1.0 / n);
  EXPECT_NEAR(std::log(change) / std::log(b), n, 1e-12);  // log_b D_change = c_num
  for (int i = 0; i < n; ++i) EXPECT_NEAR(d[std::size_t(i)], std::pow(b, n - i), 1e-9);
  EXPECT_NEAR(d[0], change, 1e-9);
  for (int i = 1; i < n; ++i) EXPECT_LT(d[std::size_t(i)], d[std::size_t(i - 1)]);
}

TEST(Depth, UniformSpacingFallsLinearlyToZero) {
  const std::vector<double> d = depth_spacing(5, DepthSpacing::uniform, 400);
  const std::vector<double> want{400, 300, 200, 100, 0};
  for (std::size_t i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(d[i], want[i]);
}

TEST(Depth, RejectsSpacingThatCannotDecrease) {
  EXPECT_THROW(depth_spacing(5, DepthSpacing::log, 1.0), InputError);
  EXPECT_THROW(depth_spacing(5, DepthSpacing::uniform, 0.0), InputError);
}

TEST(Depth, LiftedPointsLieOnTheirPlaneAndProjectBack) {
  Camera cam;
  cam.position = {30, -40, 700};
  cam.look_at = {10, 20, -50};
  cam.up = {0.1, 1, 0};
  cam.fov_deg = 35;
  const ImageSize image{1280, 960};
  for (const Vec2& px : {Vec2(0, 0), Vec2(640, 480), Vec2(1280, 960), Vec2(123.5, 801.25)}) {
    for (double depth : {0.0, 17.0, 480.0}) {
      const Vec3 p = lift_to_depth(cam, image, px, depth, 150);
      // Eq. 3.2: the plane through position + (d + offset) * viewDir with normal -viewDir.
      const Vec3 on_plane = cam.position + (depth + 150) * cam.forward();
      EXPECT_NEAR((p - on_plane).dot(cam.forward()), 0, 1e-9);
      EXPECT_LT((cam.project(p, image) - px).norm(), 1e-9);
    }
  }
}

// Helix of radius r and pitch 2*pi*c: curvature r/(r^2+c^2), torsion c/(r^2+c^2). An RMF normal
// written as cos(theta) N + sin(theta) B in the Frenet frame turns as d(theta)/ds = -torsion.
TEST(Frames, DoubleReflectionIsRotationMinimizingOnAHelix) {
  const double r = 50, c = 20, speed = std::sqrt(r * r + c * c), torsion = c / (r * r + c * c);
  const int n = 4000;
  const double t_end = 4 * M_PI;
  std::vector<Vec3> x, t, frenet_n;
  for (int i = 0; i < n; ++i) {
    const double a = t_end * i / (n - 1);
    x.emplace_back(r * std::cos(a), r * std::sin(a), c * a);
    t.push_back(Vec3(-r * std::sin(a), r * std::cos(a), c) / speed);
    frenet_n.emplace_back(-std::cos(a), -std::sin(a), 0);
  }
  const std::vector<Frame> f = rotation_minimizing_frames(x, t, frenet_n[0]);
  for (int i = 0; i < n; ++i) {
    const Frame& fr = f[std::size_t(i)];
    EXPECT_NEAR(fr.tangent.norm(), 1, 1e-12);
    EXPECT_NEAR(fr.normal.norm(), 1, 1e-12);
    EXPECT_NEAR(fr.tangent.dot(fr.normal), 0, 1e-12);
    EXPECT_NEAR((fr.binormal - fr.tangent.cross(fr.normal)).norm(), 0, 1e-12);
    const Vec3 B = t[std::size_t(i)].cross(frenet_n[std::size_t(i)]);
    const double theta = std::atan2(fr.normal.dot(B), fr.normal.dot(frenet_n[std::size_t(i)]));
    const double s = speed * t_end * i / (n - 1);
    double expected = -torsion * s;
    expected = std::remainder(expected, 2 * M_PI);
    EXPECT_NEAR(std::remainder(theta - expected, 2 * M_PI), 0, 1e-6) << "s=" << s;
  }
}

TEST(Frames, OrthogonalToHandlesParallelHints) {
  const Vec3 t(0, 0, 1);
  EXPECT_NEAR(orthogonal_to(t, Vec3(0, 0, 5)).dot(t), 0, 1e-15);
  EXPECT_NEAR((orthogonal_to(t, Vec3(0, 2, 1)) - Vec3(0, 1, 0)).norm(), 0, 1e-15);
}

}  // namespace
}  // namespace serpentine
