// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/curve/clearance.h"

#include <limits>

namespace serpentine {

const char* fold_kind_name(FoldKind kind) { return kind == FoldKind::curvature ? "curvature" : "overlap"; }

Clearance measure_clearance(const std::vector<ClearanceSample>& x) {
  const double inf = std::numeric_limits<double>::infinity();
  Clearance out;
  out.min_curvature_ratio = out.min_gap_ratio = inf;
  const std::size_t n = x.size();
  auto curvature_ratio = [&](std::size_t i) {  // radius of curvature / radius
    return x[i].radius > 0 ? x[i].radius_of_curvature / x[i].radius : inf;
  };
  for (std::size_t i = 0; i < n; ++i)
    if (curvature_ratio(i) < out.min_curvature_ratio)
      out.min_curvature_ratio = curvature_ratio(i), out.curvature_worst_s = x[i].s;
  // Runs of samples that fold, each reported once at its worst.
  for (std::size_t i = 0; i < n;) {
    if (!(curvature_ratio(i) < 1)) {
      ++i;
      continue;
    }
    ClearancePlace p;
    p.kind = FoldKind::curvature;
    for (; i < n && curvature_ratio(i) < 1; ++i)
      if (1 / curvature_ratio(i) > p.ratio)
        p.ratio = 1 / curvature_ratio(i), p.s = x[i].s, p.position = x[i].point;
    out.places.push_back(p);
  }
  // Far-apart pairs: the smallest gap ratio, and runs of first samples that touch another row.
  std::vector<ClearancePlace> worst(n);  // per first sample: its worst touching pair (ratio 0: none)
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j) {
      const double sum = x[i].radius + x[j].radius;
      if (!(sum > 0) || x[j].s - x[i].s <= 1.05 * kPi / 2 * sum) continue;
      const double gap = (x[i].point - x[j].point).norm();
      if (gap / sum < out.min_gap_ratio)
        out.min_gap_ratio = gap / sum, out.gap_worst_s0 = x[i].s, out.gap_worst_s1 = x[j].s;
      if (gap < sum && sum / std::max(gap, 1e-12) > worst[i].ratio)
        worst[i] = {FoldKind::overlap, x[i].s, x[j].s, sum / std::max(gap, 1e-12), x[i].point};
    }
  for (std::size_t i = 0; i < n;) {
    if (worst[i].ratio == 0) {
      ++i;
      continue;
    }
    ClearancePlace p = worst[i];
    for (; i < n && worst[i].ratio > 0; ++i)
      if (worst[i].ratio > p.ratio) p = worst[i];
    out.places.push_back(p);
  }
  return out;
}

}  // namespace serpentine
