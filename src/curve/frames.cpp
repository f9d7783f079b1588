// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/curve/frames.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/nurbs.h"

namespace serpentine {

Vec3 orthogonal_to(const Vec3& t, const Vec3& hint) {
  Vec3 r = hint - hint.dot(t) * t;
  if (r.squaredNorm() < 1e-18 * std::max(1.0, hint.squaredNorm())) {  // |r| < 1e-9 · max(1, |hint|)
    const Vec3 axis = std::abs(t.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY();
    r = axis - axis.dot(t) * t;
  }
  return r.normalized();
}

std::vector<Frame> rotation_minimizing_frames(const std::vector<Vec3>& x, const std::vector<Vec3>& t,
                                              const Vec3& r0) {
  std::vector<Frame> frames(x.size());
  if (x.empty()) return frames;
  Vec3 r = orthogonal_to(t[0], r0);
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (i > 0) {
      // Reflect by the bisector plane of x_i - x_{i-1}, then by the one that maps the tangent home.
      const Vec3 v1 = x[i] - x[i - 1];
      const double c1 = v1.dot(v1);
      Vec3 rl = r, tl = t[i - 1];
      if (c1 > 0) {
        rl = r - (2 / c1) * v1.dot(r) * v1;
        tl = t[i - 1] - (2 / c1) * v1.dot(t[i - 1]) * v1;
      }
      const Vec3 v2 = t[i] - tl;
      const double c2 = v2.dot(v2);
      r = c2 > 0 ? Vec3(rl - (2 / c2) * v2.dot(rl) * v2) : rl;
      r = orthogonal_to(t[i], r);  // remove round-off drift
    }
    frames[i].origin = x[i];
    frames[i].tangent = t[i];
    frames[i].normal = r;
    frames[i].binormal = t[i].cross(r);
  }
  return frames;
}

std::vector<Frame> curve_frames(const NurbsCurve& curve, const ArcLength& arc, int count, const Vec3& hint) {
  const std::vector<double> us = arc.uniform_params(count);
  std::vector<Vec3> x, t;
  for (double u : us) {
    const auto d = curve.derivatives(u, 1);
    x.push_back(d[0]);
    t.push_back(d[1].normalized());
  }
  std::vector<Frame> frames = rotation_minimizing_frames(x, t, hint);
  for (std::size_t i = 0; i < frames.size(); ++i) {
    frames[i].u = us[i];
    frames[i].s = arc.total() * double(i) / double(count - 1);
  }
  return frames;
}

FrameTable::FrameTable(std::vector<Frame> frames) : frames_(std::move(frames)) {
  if (frames_.size() < 2) throw std::invalid_argument("FrameTable: at least two frames expected");
  step_ = frames_[1].s - frames_[0].s;
  if (!(step_ > 0)) throw std::invalid_argument("FrameTable: frames at increasing arc length expected");
  inverse_step_ = 1 / step_;
  auto orthonormal = [](const Frame& f) {
    return std::abs(f.tangent.squaredNorm() - 1) < 1e-12 && std::abs(f.normal.squaredNorm() - 1) < 1e-12 &&
           std::abs(f.tangent.dot(f.normal)) < 1e-12;
  };
  blend_.resize(frames_.size() - 1);
  for (std::size_t i = 0; i + 1 < frames_.size(); ++i) {
    const Frame &a = frames_[i], &b = frames_[i + 1];
    blend_[i] = orthonormal(a) && orthonormal(b)
                    ? std::array<double, 3>{1 - a.tangent.dot(b.tangent), 1 - a.normal.dot(b.normal),
                                            a.normal.dot(b.tangent) + b.normal.dot(a.tangent)}
                    : std::array<double, 3>{std::nan(""), 0.0, 0.0};
  }
}

FrameTable::FrameTable(const NurbsCurve& curve, const ArcLength& arc, int count, const Vec3& hint)
    : FrameTable(curve_frames(curve, arc, count, hint)) {}

Frame FrameTable::on_curve(const NurbsCurve& curve, const ArcLength& arc, double s) const {
  const std::size_t i = std::min(frames_.size() - 1, std::size_t(std::max(0.0, s / step_)));
  const double u = arc.param_at(s);
  const auto d = curve.derivatives(u, 1);
  Frame f = rotation_minimizing_frames({frames_[i].origin, d[0]}, {frames_[i].tangent, d[1].normalized()},
                                       frames_[i].normal)[1];
  f.s = s;
  f.u = u;
  return f;
}

}  // namespace serpentine
