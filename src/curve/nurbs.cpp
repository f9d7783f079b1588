// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/curve/nurbs.h"

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <stdexcept>
#include <string>

#include "serpentine/core/error.h"

namespace serpentine {
namespace {

using Vec4 = Eigen::Vector4d;

/// A2.3: basis functions and their derivatives up to `order` (at most `p`) at u in span i:
/// ders[k][j] is the k-th derivative of N_{i-p+j,p}. On the stack: the curve's hot loops (arc
/// length, frames, tube rings) call this millions of times.
using BasisTable = std::array<std::array<double, NurbsCurve::kMaxDegree + 1>, NurbsCurve::kMaxDegree + 1>;

void basis_derivatives(const std::vector<double>& U, int i, double u, int p, int order, BasisTable& ders) {
  if (p < 1 || p > NurbsCurve::kMaxDegree)
    throw std::invalid_argument("nurbs.degree: 1 to " + std::to_string(NurbsCurve::kMaxDegree) + " expected");
  BasisTable ndu;
  std::array<double, NurbsCurve::kMaxDegree + 1> left{}, right{};
  ndu[0][0] = 1.0;
  for (int j = 1; j <= p; ++j) {
    left[std::size_t(j)] = u - U[std::size_t(i + 1 - j)];
    right[std::size_t(j)] = U[std::size_t(i + j)] - u;
    double saved = 0.0;
    for (int r = 0; r < j; ++r) {
      ndu[std::size_t(j)][std::size_t(r)] = right[std::size_t(r + 1)] + left[std::size_t(j - r)];
      const double temp = ndu[std::size_t(r)][std::size_t(j - 1)] / ndu[std::size_t(j)][std::size_t(r)];
      ndu[std::size_t(r)][std::size_t(j)] = saved + right[std::size_t(r + 1)] * temp;
      saved = left[std::size_t(j - r)] * temp;
    }
    ndu[std::size_t(j)][std::size_t(j)] = saved;
  }
  const int n = std::min(order, p);
  for (int k = 0; k <= order; ++k) ders[std::size_t(k)].fill(0.0);
  for (int j = 0; j <= p; ++j) ders[0][std::size_t(j)] = ndu[std::size_t(j)][std::size_t(p)];
  std::array<std::array<double, NurbsCurve::kMaxDegree + 1>, 2> a;
  for (int r = 0; r <= p; ++r) {
    int s1 = 0, s2 = 1;
    a[0][0] = 1.0;
    for (int k = 1; k <= n; ++k) {
      double d = 0.0;
      const int rk = r - k, pk = p - k;
      if (r >= k) {
        a[std::size_t(s2)][0] = a[std::size_t(s1)][0] / ndu[std::size_t(pk + 1)][std::size_t(rk)];
        d = a[std::size_t(s2)][0] * ndu[std::size_t(rk)][std::size_t(pk)];
      }
      const int j1 = rk >= -1 ? 1 : -rk;
      const int j2 = (r - 1 <= pk) ? k - 1 : p - r;
      for (int j = j1; j <= j2; ++j) {
        a[std::size_t(s2)][std::size_t(j)] =
            (a[std::size_t(s1)][std::size_t(j)] - a[std::size_t(s1)][std::size_t(j - 1)]) /
            ndu[std::size_t(pk + 1)][std::size_t(rk + j)];
        d += a[std::size_t(s2)][std::size_t(j)] * ndu[std::size_t(rk + j)][std::size_t(pk)];
      }
      if (r <= pk) {
        a[std::size_t(s2)][std::size_t(k)] =
            -a[std::size_t(s1)][std::size_t(k - 1)] / ndu[std::size_t(pk + 1)][std::size_t(r)];
        d += a[std::size_t(s2)][std::size_t(k)] * ndu[std::size_t(r)][std::size_t(pk)];
      }
      ders[std::size_t(k)][std::size_t(r)] = d;
      std::swap(s1, s2);
    }
  }
  int factor = p;
  for (int k = 1; k <= n; ++k) {
    for (int j = 0; j <= p; ++j) ders[std::size_t(k)][std::size_t(j)] *= factor;
    factor *= (p - k);
  }
}

double binomial(int n, int k) {
  double b = 1;
  for (int i = 1; i <= k; ++i) b = b * (n - k + i) / i;
  return b;
}

}  // namespace

void NurbsCurve::validate() const {
  const std::size_t n1 = control_points.size();
  if (degree < 1 || degree > kMaxDegree)
    throw std::invalid_argument("nurbs.degree: 1 to " + std::to_string(kMaxDegree) + " expected");
  if (n1 < std::size_t(degree + 1))
    throw std::invalid_argument("nurbs.control_points: at least degree+1 points expected");
  if (weights.size() != n1)
    throw std::invalid_argument("nurbs.weights: one weight per control point expected");
  for (double w : weights)
    if (!(w > 0)) throw std::invalid_argument("nurbs.weights: weights > 0 expected");
  if (knots.size() != n1 + std::size_t(degree) + 1)
    throw std::invalid_argument("nurbs.knots: control points + degree + 1 knots expected");
  for (std::size_t i = 1; i < knots.size(); ++i)
    if (knots[i] < knots[i - 1]) throw std::invalid_argument("nurbs.knots: non-decreasing knots expected");
  if (!(u_max() > u_min())) throw std::invalid_argument("nurbs.knots: a non-empty parameter range expected");
}

int NurbsCurve::find_span(double u) const {
  const int n = int(control_points.size()) - 1;
  if (u >= knots[std::size_t(n + 1)]) {
    int i = n;
    while (i > degree && knots[std::size_t(i)] >= knots[std::size_t(n + 1)]) --i;
    return i;
  }
  if (u <= knots[std::size_t(degree)]) {
    int i = degree;
    while (knots[std::size_t(i + 1)] <= u) ++i;
    return i;
  }
  const auto it = std::upper_bound(knots.begin() + degree, knots.begin() + n + 1, u);
  return int(it - knots.begin()) - 1;
}

NurbsCurve::Derivatives NurbsCurve::derivatives(double u, int order) const {
  if (order < 0 || order > kMaxOrder)
    throw std::invalid_argument("nurbs derivatives: order 0 to " + std::to_string(kMaxOrder) + " expected");
  u = std::clamp(u, u_min(), u_max());
  const int p = degree, span = find_span(u);
  BasisTable ders;
  basis_derivatives(knots, span, u, p, order, ders);
  // Derivatives of the homogeneous curve (w*P, w).
  std::array<Vec4, kMaxOrder + 1> aw;
  for (int k = 0; k <= order; ++k) aw[std::size_t(k)].setZero();
  for (int j = 0; j <= p; ++j) {
    const std::size_t idx = std::size_t(span - p + j);
    const double w = weights[idx];
    const Vec3 pw = control_points[idx] * w;
    const Vec4 h(pw.x(), pw.y(), pw.z(), w);
    for (int k = 0; k <= order; ++k) aw[std::size_t(k)] += ders[std::size_t(k)][std::size_t(j)] * h;
  }
  // A4.2: C^(k) = (A^(k) - sum_i binom(k,i) w^(i) C^(k-i)) / w.
  Derivatives ck;
  for (Vec3& c : ck) c.setZero();
  for (int k = 0; k <= order; ++k) {
    Vec3 v = aw[std::size_t(k)].head<3>();
    for (int i = 1; i <= k; ++i) v -= binomial(k, i) * aw[std::size_t(i)].w() * ck[std::size_t(k - i)];
    ck[std::size_t(k)] = v / aw[0].w();
  }
  return ck;
}

Vec3 NurbsCurve::point(double u) const { return derivatives(u, 0)[0]; }

std::vector<double> NurbsCurve::basis(double u) const {
  u = std::clamp(u, u_min(), u_max());
  const int span = find_span(u);
  BasisTable ders;
  basis_derivatives(knots, span, u, degree, 0, ders);
  std::vector<double> all(control_points.size(), 0.0);
  for (int j = 0; j <= degree; ++j) all[std::size_t(span - degree + j)] = ders[0][std::size_t(j)];
  return all;
}

std::vector<double> clamped_uniform_knots(int count, int degree) {
  std::vector<double> k;
  const int interior = count - degree - 1;
  for (int i = 0; i <= degree; ++i) k.push_back(0.0);
  for (int i = 1; i <= interior; ++i) k.push_back(double(i) / (interior + 1));
  for (int i = 0; i <= degree; ++i) k.push_back(1.0);
  return k;
}

NurbsCurve insert_knot(const NurbsCurve& c, double u) {
  const int p = c.degree, k = c.find_span(u), n = int(c.control_points.size()) - 1;
  auto hom = [&](int i) {
    const Vec3 pw = c.control_points[std::size_t(i)] * c.weights[std::size_t(i)];
    return Vec4(pw.x(), pw.y(), pw.z(), c.weights[std::size_t(i)]);
  };
  std::vector<Vec4> q;
  for (int i = 0; i <= n + 1; ++i) {
    if (i <= k - p)
      q.push_back(hom(i));
    else if (i > k)
      q.push_back(hom(i - 1));
    else {
      const double a =
          (u - c.knots[std::size_t(i)]) / (c.knots[std::size_t(i + p)] - c.knots[std::size_t(i)]);
      q.push_back(a * hom(i) + (1 - a) * hom(i - 1));
    }
  }
  NurbsCurve out;
  out.degree = p;
  out.knots = c.knots;
  out.knots.insert(out.knots.begin() + k + 1, u);
  for (const Vec4& h : q) {
    out.control_points.push_back(h.head<3>() / h.w());
    out.weights.push_back(h.w());
  }
  return out;
}

NurbsCurve clamped_bspline(const std::vector<Vec3>& control, int degree) {
  NurbsCurve c;
  c.degree = std::min(degree, int(control.size()) - 1);
  c.control_points = control;
  c.weights.assign(control.size(), 1.0);
  c.knots = clamped_uniform_knots(int(control.size()), c.degree);
  c.validate();
  return c;
}

}  // namespace serpentine
