// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// From the curve parameters of a scene to the 3D NURBS snaking curve (thesis Algorithm 3.1):
/// grid → min-turn path → moved nodes → depths → control points, weights, tangents → sections.

#include <optional>
#include <string>
#include <vector>

#include "serpentine/core/camera.h"
#include "serpentine/curve/depth.h"
#include "serpentine/curve/grid.h"
#include "serpentine/curve/nurbs.h"
#include "serpentine/curve/path.h"

namespace serpentine {

class Progress;

/// A node moved in 2D after the path is found (Figures 6.5, 6.6).
struct NodeMove {
  Cell node;
  Vec2 to;  ///< new pixel position
};

/// A control-point weight override for the node of a cell (Figure 3.14).
struct NodeWeight {
  Cell node;
  double weight = 1;  ///< > 0
};

/// The `curve` block of a scene (docs/scene.md, docs/curve.md); pixels, world units, degrees.
struct CurveParams {
  Box2 box{200, 150, 1080, 810};  ///< bounding area B, pixels
  int rows = 3, cols = 4;         ///< grid size
  Vec2 start_px{220, 170};        ///< the start node is the node nearest to this pixel
  Vec2 end_px{1060, 790};         ///< the end node is the node nearest to this pixel
  std::vector<Cell> exclude;
  std::vector<NodeMove> moves;
  DepthSpacing spacing = DepthSpacing::log;
  double depth_change = 500;  ///< D_change, world units
  double depth_offset = 150;  ///< distance from the viewpoint to the nearest node's plane
  int degree = 3;
  double turn_weight_135 = 0.75;  ///< weight of control points where the path turns by 135°
  std::vector<NodeWeight> weights;
  std::optional<Vec3> start_tangent, end_tangent;  ///< forced tangents, world directions
  double time_limit_s = 60;  ///< seconds for the path search (0: none); past it, the best path found
  /// The first node's world position (default: its pixel lifted to its depth).
  std::optional<Vec3> start_point;
  // Caps that face the eye (docs/curve.md, "Caps that face the eye").
  bool cap_facing = true;      ///< turn every section's end toward the eye (false: the thesis's curve)
  double cap_facing_deg = 45;  ///< a cap faces the eye when its tangent is within this angle of it
  /// Per section: its cap's radius, world units, which the turn toward the eye must not fold (missing
  /// or 0: not known, the turn takes its length from the curve's).
  std::vector<double> cap_radius;
  /// Per section: the tube's (or structure's) radius before it flares into its cap, world units: the
  /// turns must not fold it or bring rows of the snake together (missing or 0: not known, not checked).
  std::vector<double> section_radius;
  std::vector<double> cap_tilt_deg;  ///< per section: its cap's tilt toward the eye (missing: 0)
};

/// A cap's face may lean at most this far from the direction to the eye once tilted (docs/curve.md).
constexpr double kCapFaceLimitDeg = 30;

/// One section of the curve, as fractions of its arc length.
struct CurveSection {
  double start = 0, end = 1;
};

/// How one section's end was turned toward the eye (docs/curve.md, "Caps that face the eye").
struct CapAim {
  bool turned = false;          ///< control points were added so that the curve heads toward the eye here
  double half_length = 0;       ///< the straight stretch on either side of the cap, world units
  double bend_radius = 0;       ///< the smallest radius of curvature within 1.6 half-lengths of the cap
  double moved = 0;             ///< the section end's shift along the curve, a fraction of its length
  bool short_of_depth = false;  ///< not turned: for want of depth the turn would have folded the cap
  std::string why_not;          ///< why the cap does not face the eye within the limit ("" when it does)
};

/// The snaking curve and everything it was made from.
struct SnakingCurve {
  Grid grid;
  Cell start, end;
  PathResult path;
  std::vector<Vec2> pixels;       ///< #path nodes, pixel positions after moves
  std::vector<double> depths;     ///< #path nodes, d_i, world units
  std::vector<Vec3> node_points;  ///< #path nodes, lifted to 3D, world units
  NurbsCurve nurbs;
  std::vector<int> control_node;  ///< #control points: index into path nodes, -1 if injected
  std::vector<CurveSection> sections;
  std::vector<CapAim> caps;          ///< #sections: how each section's end was turned toward the eye
  double cap_facing_deg = 45;        ///< the parameters' limit, for the metrics
  std::vector<double> cap_tilt_deg;  ///< #sections: the caps' tilts, for the metrics
};

/// The min-turn path of the parameters' grid (box, rows, cols, exclusions), from the node nearest
/// `start_px` to the node nearest `end_px`, within `time_limit_s`.
/// @throw InputError for invalid parameters (fields relative to the `curve` block, e.g. `grid`)
/// @throw InfeasibleError when no path exists
PathResult solve_curve_path(const CurveParams& params, Progress* progress = nullptr);

/// Builds the snaking curve along `path`, the parameters' path (solve_curve_path of the same grid,
/// start and end; parameters that do not change the grid may differ, e.g. start_point).
/// @param section_lengths relative section lengths (> 0), normalized to sum to one
/// @throw InputError for invalid parameters, or a path that does not belong to the grid
SnakingCurve build_snaking_curve(const CurveParams& params, const Camera& camera, const ImageSize& image,
                                 const std::vector<double>& section_lengths, const PathResult& path);

/// solve_curve_path, then build_snaking_curve along it.
SnakingCurve build_snaking_curve(const CurveParams& params, const Camera& camera, const ImageSize& image,
                                 const std::vector<double>& section_lengths, Progress* progress = nullptr);

/// Whether the path turns by 135° at interior node `i` in grid terms (index directions, so that
/// non-square cells keep the thesis's classification).
bool turns_135(const std::vector<Cell>& nodes, std::size_t i);

}  // namespace serpentine
