// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The one clearance check of anything swept along a curve, tubes and deformed structures alike
/// (docs/tubes.md, docs/deformation.md): where the swept radius exceeds the bend's radius of
/// curvature (it folds over), and where parts of the curve far apart along it come closer than
/// their radii (the rows of the snake touch).

#include <vector>

#include "serpentine/core/geometry.h"

namespace serpentine {

/// How a swept shape fails to clear its curve.
enum class FoldKind {
  curvature,  ///< its radius exceeds the bend's radius of curvature: it folds over
  overlap,    ///< rows of the snake closer than their radii: they touch
};
/// "curvature" or "overlap", as the reports name them.
const char* fold_kind_name(FoldKind kind);

/// One sample of the curve: arc length, position, the swept radius there and the curve's radius
/// of curvature (infinite on straight parts).
struct ClearanceSample {
  double s = 0;
  Vec3 point{0, 0, 0};
  double radius = 0;
  double radius_of_curvature = 0;
};

/// One place where the shape does not clear, at the worst sample of its run.
struct ClearancePlace {
  FoldKind kind = FoldKind::curvature;
  double s = 0;        ///< arc length of the worst sample
  double other_s = 0;  ///< overlap: the arc length of the row it touches
  double ratio = 0;    ///< curvature: radius / radius of curvature; overlap: sum of radii / gap (> 1)
  Vec3 position{0, 0, 0};
};

/// The minima over the whole curve and the places that fail.
struct Clearance {
  double min_curvature_ratio = 0;  ///< min of radius of curvature / radius (< 1 folds)
  double curvature_worst_s = 0;
  double min_gap_ratio = 0;  ///< min over far-apart pairs of distance / sum of radii (< 1 touches)
  double gap_worst_s0 = 0, gap_worst_s1 = 0;
  std::vector<ClearancePlace> places;  ///< each run of failing samples, once, in curve order by kind
};

/// Two samples are far apart along the curve when their arc lengths differ by more than a half
/// turn around their radii with 5% to spare, s_j - s_i > 1.05 · π/2 · (r_i + r_j): nearer pairs
/// are the same bend, which the curvature test covers. O(n²) in the samples.
/// @param samples in increasing arc length
Clearance measure_clearance(const std::vector<ClearanceSample>& samples);

}  // namespace serpentine
