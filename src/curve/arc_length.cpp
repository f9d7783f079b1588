// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/curve/arc_length.h"

#include <algorithm>
#include <array>
#include <cmath>

#include <tbb/parallel_for.h>

namespace serpentine {
namespace {
// 5-point Gauss–Legendre nodes and weights on [-1, 1].
constexpr std::array<double, 5> kNodes{0.0, -0.5384693101056831, 0.5384693101056831, -0.9061798459386640,
                                       0.9061798459386640};
constexpr std::array<double, 5> kWeights{0.5688888888888889, 0.4786286704993665, 0.4786286704993665,
                                         0.2369268850561891, 0.2369268850561891};
}  // namespace

ArcLength::ArcLength(const NurbsCurve& curve, int per_span) : curve_(curve) {
  u_.push_back(curve.u_min());
  s_.push_back(0.0);
  for (std::size_t i = std::size_t(curve.degree); i + 1 < curve.knots.size() - std::size_t(curve.degree);
       ++i) {
    const double a = curve.knots[i], b = curve.knots[i + 1];
    if (!(b > a)) continue;
    for (int j = 1; j <= per_span; ++j) {
      const double u0 = u_.back(), u1 = a + (b - a) * j / per_span;
      s_.push_back(s_.back() + integrate(u0, u1));
      u_.push_back(u1);
    }
  }
}

double ArcLength::integrate(double a, double b) const {
  const double half = (b - a) / 2, mid = (a + b) / 2;
  double sum = 0;
  for (std::size_t k = 0; k < kNodes.size(); ++k)
    sum += kWeights[k] * curve_.derivatives(mid + half * kNodes[k], 1)[1].norm();
  return sum * half;
}

double ArcLength::length_at(double u) const {
  u = std::clamp(u, u_.front(), u_.back());
  const auto it = std::upper_bound(u_.begin(), u_.end(), u);
  const std::size_t i = it == u_.begin() ? 0 : std::size_t(it - u_.begin()) - 1;
  return s_[i] + integrate(u_[i], u);
}

double ArcLength::param_at(double s) const {
  s = std::clamp(s, 0.0, total());
  const auto it = std::upper_bound(s_.begin(), s_.end(), s);
  std::size_t i = it == s_.begin() ? 0 : std::size_t(it - s_.begin()) - 1;
  if (i + 1 >= u_.size()) return u_.back();
  double lo = u_[i], hi = u_[i + 1];
  double u = lo + (hi - lo) * (s - s_[i]) / std::max(s_[i + 1] - s_[i], 1e-300);
  const double tol = 1e-12 * std::max(total(), 1.0);
  // Newton steps safeguarded by bisection inside [lo, hi].
  for (int iter = 0; iter < 50; ++iter) {
    const double f = s_[i] + integrate(u_[i], u) - s;
    if (std::abs(f) < tol) break;
    if (f > 0)
      hi = u;
    else
      lo = u;
    const double speed = curve_.derivatives(u, 1)[1].norm();
    double next = speed > 0 ? u - f / speed : (lo + hi) / 2;
    if (!(next > lo && next < hi)) next = (lo + hi) / 2;
    u = next;
  }
  return u;
}

std::vector<double> ArcLength::uniform_params(int count) const {
  // Each its own Newton iteration, in parallel (serially, a frame table's were a tenth of the
  // demo's time, with the other core idle).
  std::vector<double> us(std::size_t(std::max(count, 0)));
  tbb::parallel_for(tbb::blocked_range<int>(0, count, 64), [&](const auto& range) {
    for (int i = range.begin(); i != range.end(); ++i)
      us[std::size_t(i)] = param_at(total() * i / (count - 1));
  });
  return us;
}

}  // namespace serpentine
