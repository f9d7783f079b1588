// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The sweep map of thesis sections 4.1.4–4.1.5: a point's arc length and frame coordinates on the
/// structure's skeleton, carried to the same coordinates on the snaking curve. Both curves are
/// sampled densely in arc length with rotation-minimizing frames and extended straight past their
/// ends, so the rounded ends of a structure map too.

#include <array>
#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "serpentine/curve/clearance.h"
#include "serpentine/curve/frames.h"

namespace serpentine {

struct NurbsCurve;

/// A curve as rotation-minimizing frames at equal arc-length steps, with a spatial hash for
/// nearest-point queries. Past either end it continues as the straight line of its end tangent,
/// with the end frame.
class SweepCurve {
 public:
  /// Frames every `step` (world units) along `curve`, the first normal `normal_hint` made
  /// orthogonal to the start tangent.
  /// @param cell the spatial hash's cell size: about the distance of typical queries from the
  ///        curve (0: six steps)
  SweepCurve(const NurbsCurve& curve, double step, const Vec3& normal_hint, double cell = 0);
  /// A curve from frames already equally spaced in arc length (s of frame i = i * step), >= 2.
  explicit SweepCurve(std::vector<Frame> frames, double cell = 0);

  double length() const { return table_.length(); }
  double step() const { return table_.step(); }
  const std::vector<Frame>& frames() const { return table_.frames(); }
  /// The frame at arc length `s` (interpolated between samples; extended past the ends).
  Frame at(double s) const { return table_.at(s); }
  /// (s, x, y): `p` = at(s).origin + x·normal + y·binormal, s the nearest point's arc length
  /// (any real number: past the ends the straight extension counts).
  Vec3 local(const Vec3& p) const;
  /// The samples within `radius` of `centre` (for many queries near one place), in curve order.
  std::vector<int> samples_near(const Vec3& centre, double radius) const;
  /// local(), the nearest sample taken from `candidates` (which must hold it); nullopt when none
  /// of them is within `reach` of `p`.
  std::optional<Vec3> local(const Vec3& p, const std::vector<int>& candidates, double reach) const;
  /// The samples within `radius` of `centre` for queries within `spread` of it (a leaf of voxels),
  /// in curve order, in runs of consecutive samples. Where along every run the squared distances
  /// from any such query are a convex sequence (each sample's second difference, against its
  /// distance from the centre plus the spread), the nearest sample of a run is found by a descent
  /// from the run's nearest to the last query: two or three distances a query instead of thirty
  /// (docs/deformation.md, "On VDB grids").
  struct Neighbourhood {
    std::vector<int> candidates;
    std::vector<std::array<int, 2>> runs;  ///< each run's first and last sample
    std::vector<int> last;                 ///< each run's nearest sample to the last query
    bool convex = false;                   ///< every run convex: the descent serves
  };
  Neighbourhood neighbourhood(const Vec3& centre, double radius, double spread) const;
  /// local(p, near.candidates, reach), by the descent where `near` is convex (`p` within its
  /// spread of its centre).
  std::optional<Vec3> local(const Vec3& p, Neighbourhood& near, double reach) const;
  /// The inverse of local().
  Vec3 world(const Vec3& local) const;
  /// The curve's radius of curvature at arc length `s`, from the turn of neighbouring tangents
  /// (infinite on straight parts).
  double radius_of_curvature(double s) const;

 private:
  using CellKey = std::array<int, 3>;
  std::size_t nearest(const Vec3& p) const;
  std::size_t nearest_by_rings(const Vec3& p) const;
  std::ptrdiff_t near_cell(const CellKey& c) const;  ///< c's index in the candidates' box, or -1
  Vec3 refine(const Vec3& p, std::size_t i) const;
  int bucket(const CellKey& c) const;
  FrameTable table_;                                 ///< the curve stage's frame table: at() is its lookup
  double cell_ = 1;                                  ///< the spatial hash's cell size
  std::vector<std::vector<int>> buckets_;            ///< sample indices per occupied cell
  std::vector<std::pair<std::uint64_t, int>> hash_;  ///< packed occupied cell -> bucket, open addressing
  CellKey lo_{}, hi_{};                              ///< bounds of the occupied cells
  /// The cells within two of an occupied one, over a dense box from near_lo_: the blocks of kBlock
  /// consecutive samples (block b: samples b·kBlock ..) that hold the samples that can be the
  /// nearest to a point in each (near_samples_[near_first_[c] .. near_first_[c + 1]], in curve
  /// order), none for the other cells of the box; the box is empty when it would hold over 4M cells.
  static constexpr int kBlock = 8;
  CellKey near_lo_{}, near_dims_{};
  std::vector<int> near_first_, near_samples_;
  /// Per cell of the box: its blocks are one run of consecutive samples whose squared distances
  /// from any point of the cell are convex along it (neighbourhood()'s certificate), so nearest()
  /// may go downhill from the last query's nearest sample.
  std::vector<char> near_convex_;
  /// Per cell of the box: its bucket, or -1 (bucket() without the hash; empty with the box).
  std::vector<int> near_bucket_;
  double chord_ = 0;  ///< the longest distance between consecutive samples
  /// Each interior sample's |x_i-1 - 2 x_i + x_i+1| and half the squared lengths of its two steps
  /// (the certificate of neighbourhood()).
  std::vector<std::pair<double, double>> bend_;
};

/// How the structure is laid along its stretch of the snaking curve.
struct SweepOptions {
  double target_s0 = 0;   ///< the target arc length where the skeleton's start lands
  double target_s1 = -1;  ///< where its end lands (< 0: the target's length)
  /// Scale the cross-section by 1/sqrt(stretch) so that the volume is kept; otherwise the
  /// cross-section keeps its size and the volume grows with the stretch.
  bool preserve_volume = false;
  double roll_deg = 0;  ///< twist about the curve, growing linearly to this angle at target_s1
  /// An extra cross-section scale as a function of the target arc length (focal caps); null: 1.
  std::function<double(double)> profile;
  /// The structure's thickness about its skeleton, multiplied (`structure.scale`, and what
  /// `deform.fit: "shrink"` lowers); its length always fills its stretch of the curve.
  double scale = 1;
};

/// Source point ↔ target point.
class SweepMap {
 public:
  /// @param source the structure's skeleton, start to end
  /// @param target the snaking curve; its first normal should be the source's for no roll at the start
  SweepMap(SweepCurve source, SweepCurve target, SweepOptions options);

  const SweepCurve& source() const { return source_; }
  const SweepCurve& target() const { return target_; }
  /// Target length over source length.
  double stretch() const { return stretch_; }
  /// The cross-section scale before the profile: options.scale, divided by sqrt(stretch) when the
  /// volume is kept.
  double cross_scale() const { return cross_; }
  double target_s0() const { return s0_; }
  double target_s1() const { return s1_; }

  /// Where a point of the structure goes.
  Vec3 forward(const Vec3& p) const;
  /// Where a point goes when it is carried rigidly with the skeleton's frame at source arc length
  /// `s` (a part attached there: a side branch, a separate component): moved and turned as that
  /// frame is, with the roll, and scaled about it as the cross-section is there (structure.scale,
  /// the fit, a focal cap), never bent or stretched.
  Vec3 rigid(const Vec3& p, double s) const;
  /// The rotation rigid() applies at source arc length `s`.
  Eigen::Matrix3d rotation_at(double s) const;
  /// Where the structure point that lands at `q` comes from (the inverse map, for grids).
  /// @param target_local if given, receives q's (s, x, y) on the target
  Vec3 inverse(const Vec3& q, Vec3* target_local = nullptr) const;
  /// inverse() of q whose (s, x, y) on the target is `target_local`.
  Vec3 inverse_local(const Vec3& target_local) const;
  /// Source arc length → target arc length.
  double to_target(double s) const { return s0_ + stretch_ * s; }
  /// The total cross-section scale at target arc length `st`.
  double scale_at(double st) const;

 private:
  double roll_at(double st) const;
  /// The cosine and sine of roll_at(st).
  std::pair<double, double> roll_cos_sin(double st) const;
  SweepCurve source_, target_;
  SweepOptions options_;
  double s0_ = 0, s1_ = 0, stretch_ = 1, cross_ = 1;
};

/// A place where the mapped structure does not clear the curve (folds over or touches another
/// row of the snake), and what to change.
struct FoldOver : ClearancePlace {
  std::string remedy;
};

/// Where the structure, of radial extent `radius(s)` about its skeleton (source arc length s, world
/// units), folds once mapped: measure_clearance (curve/clearance.h, the tubes' check) on its
/// stretch of the target, sampled as the tubes are, with the mapped radius. Each place is reported
/// once, at the worst point of its run, with a remedy.
std::vector<FoldOver> find_fold_overs(const SweepMap& map, const std::function<double(double)>& radius);

/// The extent of a structure about the map's source skeleton.
struct RadialProfile {
  double bin = 1;               ///< source arc length per bin
  std::vector<double> radius;   ///< max distance from the skeleton per bin (and its neighbours)
  double s_min = 0, s_max = 0;  ///< source arc lengths of the points' extremes (past the ends too)
  double r_max = 0;             ///< the largest distance from the skeleton
  double at(double s) const;    ///< the radius of the bin nearest `s`
};

/// The radial extent of `points` (the structure's surface) about the map's source skeleton.
RadialProfile radial_profile(const SweepMap& map, const std::vector<Vec3>& points, double bin);

}  // namespace serpentine
