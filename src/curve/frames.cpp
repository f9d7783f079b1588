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
}

FrameTable::FrameTable(const NurbsCurve& curve, const ArcLength& arc, int count, const Vec3& hint)
    : FrameTable(curve_frames(curve, arc, count, hint)) {}

namespace {

/// Scales `v` to unit length when it is within 1e-3 of it in squared length, as the blend of two
/// neighbouring samples' unit vectors is: the series of 1 / √(1 + e) to e², off by under e³/3
/// (4e-10), where √ and a division were half of interpolating a frame (docs/deformation.md,
/// "Benchmarks"). False, and `v` unchanged, otherwise.
bool scale_to_unit(Vec3& v) {
  const double e = v.squaredNorm() - 1;
  if (!(std::abs(e) < 1e-3)) return false;
  v *= 1 - e * (0.5 - 0.375 * e);
  return true;
}

}  // namespace

Frame FrameTable::at(double s) const {
  Frame f;
  if (s <= 0 || s >= length()) {
    f = s <= 0 ? frames_.front() : frames_.back();
    f.origin += (s <= 0 ? s : s - length()) * f.tangent;
  } else {
    const auto [i, w] = segment(s);
    const Frame &a = frames_[i], &b = frames_[i + 1];
    f.origin = (1 - w) * a.origin + w * b.origin;
    f.tangent = (1 - w) * a.tangent + w * b.tangent;
    if (!scale_to_unit(f.tangent)) f.tangent.normalize();
    const Vec3 hint = (1 - w) * a.normal + w * b.normal;
    f.normal = hint - hint.dot(f.tangent) * f.tangent;
    if (!scale_to_unit(f.normal)) f.normal = orthogonal_to(f.tangent, hint);
    f.binormal = f.tangent.cross(f.normal);
    f.u = (1 - w) * a.u + w * b.u;
  }
  f.s = s;
  return f;
}

std::pair<std::size_t, double> FrameTable::segment(double s) const {
  const double x = s * inverse_step_;
  const std::size_t i = std::min(frames_.size() - 2, std::size_t(x));
  return {i, x - double(i)};
}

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
