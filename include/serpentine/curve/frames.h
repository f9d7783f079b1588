// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Rotation-minimizing frames along a curve (thesis section 4.1.4) by the double reflection method
/// of Wang, Jüttler, Zheng and Liu, "Computation of Rotation Minimizing Frames", ACM TOG 2008.

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <utility>
#include <vector>

#include "serpentine/core/geometry.h"

namespace serpentine {

struct NurbsCurve;
class ArcLength;

/// A frame on a curve: unit tangent, normal and binormal (right-handed: binormal = tangent × normal).
struct Frame {
  Vec3 origin;
  Vec3 tangent, normal, binormal;
  double s = 0;  ///< arc length from the curve's start, world units
  double u = 0;  ///< curve parameter
};

/// Double-reflection frames at sample points `x` (#N) with unit tangents `t` (#N), starting from
/// normal `r0` (projected orthogonal to t[0] and normalized). Fourth-order accurate in the step.
std::vector<Frame> rotation_minimizing_frames(const std::vector<Vec3>& x, const std::vector<Vec3>& t,
                                              const Vec3& r0);

/// A unit vector orthogonal to `t`, as close to `hint` as possible (any orthogonal vector when
/// `hint` is parallel to `t`).
Vec3 orthogonal_to(const Vec3& t, const Vec3& hint);

/// Rotation-minimizing frames at `count` points equally spaced in arc length along `curve`; the
/// first normal is `hint` made orthogonal to the start tangent.
std::vector<Frame> curve_frames(const NurbsCurve& curve, const ArcLength& arc, int count, const Vec3& hint);

/// The one frame table of the program: rotation-minimizing frames equally spaced in arc length
/// along a curve (curve_frames), looked up by arc length. Tubes and sweeps share it, so a tube and a
/// structure laid along the same curve turn alike.
class FrameTable {
 public:
  /// Frames already equally spaced in arc length (s of frame i = i · step), at least two.
  /// @throw std::invalid_argument for fewer frames or a step that is not positive
  explicit FrameTable(std::vector<Frame> frames);
  /// `count` frames along `curve` (curve_frames).
  FrameTable(const NurbsCurve& curve, const ArcLength& arc, int count, const Vec3& hint);

  const std::vector<Frame>& frames() const { return frames_; }
  double step() const { return step_; }
  double length() const { return frames_.back().s; }
  /// The frame at arc length `s`, interpolated between the samples around it; past the ends, the
  /// end frame carried straight along its tangent.
  Frame at(double s) const;  // inline below: two calls a deformed vertex
  /// The frame at the curve's own point at `s`: the sample before `s` carried one double-reflection
  /// step there (exact position and tangent; `arc` is `curve`'s).
  Frame on_curve(const NurbsCurve& curve, const ArcLength& arc, double s) const;

 private:
  /// The samples around interior arc length `s`: i and the weight w of sample i + 1.
  std::pair<std::size_t, double> segment(double s) const {
    const double x = s * inverse_step_;
    const std::size_t i = std::min(frames_.size() - 2, std::size_t(x));
    return {i, x - double(i)};
  }
  /// Scales `v` to unit length when it is within 1e-3 of it in squared length, as the blend of
  /// two neighbouring samples' unit vectors is: the series of 1 / √(1 + e) to e², off by under
  /// e³/3 (4e-10), where √ and a division were half of interpolating a frame
  /// (docs/deformation.md, "Benchmarks"). False, and `v` unchanged, otherwise.
  static bool scale_to_unit(Vec3& v) {
    const double e = v.squaredNorm() - 1;
    if (!(std::abs(e) < 1e-3)) return false;
    v *= unit_scale(e);
    return true;
  }
  /// 1 / √(1 + e) to e², for |e| under 1e-3.
  static double unit_scale(double e) { return 1 - e * (0.5 - 0.375 * e); }
  std::vector<Frame> frames_;
  /// Per segment (samples i, i + 1): 1 - tangent·tangent, 1 - normal·normal and
  /// a.normal·b.tangent + b.normal·a.tangent; NaN where the samples' frames are not unit and
  /// orthogonal to 1e-12.
  std::vector<std::array<double, 3>> blend_;
  double step_ = 1;
  double inverse_step_ = 1;
};

inline Frame FrameTable::at(double s) const {
  Frame f;
  if (s <= 0 || s >= length()) {
    f = s <= 0 ? frames_.front() : frames_.back();
    f.origin += (s <= 0 ? s : s - length()) * f.tangent;
  } else {
    const auto [i, w] = segment(s);
    const Frame &a = frames_[i], &b = frames_[i + 1];
    const double v = 1 - w, vw = v * w;
    f.origin = v * a.origin + w * b.origin;
    f.tangent = v * a.tangent + w * b.tangent;
    const Vec3 hint = v * a.normal + w * b.normal;
    // The blends' squared lengths from the segment's own dot products, not from the blends: for
    // unit a and b, |v·a + w·b|² = 1 - 2vw(1 - a·b), and the normal's blend meets the tangent's in
    // vw·(a.normal·b.tangent + b.normal·a.tangent). The scales then no longer wait for the blends
    // (a frame took 22 ns, most of it one chain of dependent products).
    const auto [ct, cn, d] = blend_[i];
    if (const double et = -2 * vw * ct; std::abs(et) < 1e-3) {
      const double kt = unit_scale(et), ht = kt * vw * d;
      f.tangent *= kt;
      f.normal = hint - ht * f.tangent;
      if (const double en = -2 * vw * cn - ht * ht; std::abs(en) < 1e-3)
        f.normal *= unit_scale(en);
      else
        f.normal = orthogonal_to(f.tangent, hint);
    } else {  // a wide turn between samples, or frames not unit and orthogonal (blend_ NaN)
      if (!scale_to_unit(f.tangent)) f.tangent.normalize();
      f.normal = hint - hint.dot(f.tangent) * f.tangent;
      if (!scale_to_unit(f.normal)) f.normal = orthogonal_to(f.tangent, hint);
    }
    f.binormal = f.tangent.cross(f.normal);
    f.u = v * a.u + w * b.u;
  }
  f.s = s;
  return f;
}

}  // namespace serpentine
