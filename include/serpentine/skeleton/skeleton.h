// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Curve skeletons of a structure (thesis sections 4.1.3–4.1.4): CGAL's mean curvature flow on its
/// mesh and Lee, Kashyap & Chu's medial-axis thinning of its mask, cross-checked; the branchless
/// path through a skeleton graph, smoothed by cubic B-spline reverse subdivision. CGAL stays inside
/// this stage (mcf.cpp).

#include <Eigen/Core>
#include <array>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "serpentine/core/mesh.h"
#include "serpentine/curve/frames.h"
#include "serpentine/curve/nurbs.h"
#include "serpentine/volume/volume.h"

namespace serpentine {

/// A skeleton as a graph in world coordinates.
struct SkeletonGraph {
  std::vector<Vec3> nodes;
  std::vector<std::pair<int, int>> edges;
  /// Mean curvature flow: the mesh vertices each node was contracted from (empty for thinning).
  std::vector<std::vector<int>> correspondence;
};

// ---------------------------------------------------------------------------------------------
// Mean curvature flow (CGAL)

/// CGAL::Mean_curvature_flow_skeletonization's parameters; a value left at 0 (or unset) takes
/// CGAL's default, computed from the mesh where CGAL does so.
struct McfParams {
  double max_triangle_angle_deg = 0;      ///< CGAL default 110
  double min_edge_length = 0;             ///< CGAL default 0.002 × the bounding box's diagonal
  int max_iterations = 0;                 ///< CGAL default 500
  double area_variation_factor = 0;       ///< CGAL default 0.0001: convergence when the area changes less
  double quality_speed_tradeoff = 0;      ///< CGAL default 0.1
  std::optional<bool> medially_centered;  ///< CGAL default true
  double medially_centered_speed_tradeoff = 0;  ///< CGAL default 0.2
  double time_limit_s = 120;  ///< contraction stops here (an InputError: the mesh did not converge)
};

/// A boundary loop of an open surface: a vessel's inlet or outlet (docs/skeletons.md, "Open
/// surfaces"). It is capped for the flow, and a skeleton end near it moves to its centre.
struct OpenEnd {
  Vec3 centre = Vec3::Zero();  ///< the loop's centroid (by edge length)
  Vec3 normal = Vec3::Zero();  ///< unit normal of the loop's plane (Newell's; either sign)
  double radius = 0;           ///< mean distance of its vertices from the centre
  std::size_t edges = 0;
};

/// What mesh preparation found and repaired before the flow.
struct MeshRepair {
  std::size_t merged_vertices = 0;     ///< duplicate points merged
  std::size_t removed_faces = 0;       ///< degenerate or duplicate faces dropped
  std::size_t filled_holes = 0;        ///< boundary loops capped (each also in `open_ends`)
  std::size_t dropped_components = 0;  ///< smaller connected components removed (warned)
  std::vector<OpenEnd> open_ends;      ///< every boundary loop, as it was before capping
  std::vector<std::string> warnings;
};

/// The flow's result: the graph, the parameters used and how long it ran.
struct McfResult {
  SkeletonGraph graph;  ///< correspondence: vertex indices of `mesh`
  TriangleMesh mesh;    ///< the mesh as repaired and skeletonized
  McfParams used;       ///< every parameter as CGAL ran it
  int iterations = 0;
  bool converged = false;
  MeshRepair repair;
};

/// Skeletonizes a mesh. It must become a closed, 2-manifold, single-component triangle mesh:
/// duplicate points are merged, degenerate faces removed, only the largest component kept, and
/// every boundary loop capped by a refined, faired patch (each reported in `repair`). A mesh
/// whose caps would be more than `max_cap_share` of its area (an open sheet, not a tube with
/// open ends), a non-manifold one, and a flow that does not converge within `time_limit_s`, are
/// refused. The flow is deterministic (docs/skeletons.md, "Determinism"): CGAL collapses edges in
/// the order of a set of its mesh's handles, which here compares them by their index instead of
/// their heap address.
/// @param source named in errors (the mesh file, or the volume it came from)
/// @throw InputError
McfResult mcf_skeleton(const TriangleMesh& mesh, const McfParams& params, const std::string& source,
                       double max_cap_share = 0.35);

// ---------------------------------------------------------------------------------------------
// Voxel thinning

/// Lee, Kashyap & Chu's medial-axis thinning (1994) of a 0/1 mask, resampled first to isotropic
/// voxels of its smallest spacing (nearest voxel) and padded by one voxel. Six border directions a
/// pass; a border voxel is deleted when it is not an endpoint, its deletion keeps the Euler
/// characteristic and it is simple, every condition re-checked against the current image just
/// before the deletion. The graph joins 26-adjacent skeleton voxels (world coordinates).
SkeletonGraph thin_mask(const Volume& mask);

/// The thinning on a 0/1 array of `dims` (x fastest), in place: the voxel-level algorithm alone,
/// for tests and the benchmark. Voxels on the array's border count as having background outside.
void thin_voxels(std::vector<unsigned char>& voxels, const std::array<int, 3>& dims);

// ---------------------------------------------------------------------------------------------
// From a skeleton graph to the curve the deformation uses

/// The branchless path through a skeleton graph.
struct SkeletonPath {
  std::vector<Vec3> points;  ///< the longest geodesic path (or the one between chosen ends), end to end
  /// The branch rule (docs/skeletons.md, "Branches"): leaf chains shorter than the spur length are
  /// pruned, repeatedly, shortest first; `branch_nodes` are the junctions (degree 3 or more) of
  /// what remains, and `branches` its leaves beyond two (0: branchless).
  int branches = 0;
  int branch_nodes = 0;
  int loops = 0;  ///< independent cycles longer than the spur length (cut, reported)
  /// Whether each end of `points` lies at a tip of the graph (within a spur of a leaf): only
  /// there is it extended to the structure's end. Both, for the longest path.
  std::array<bool, 2> at_tip{true, true};
  std::size_t components = 1;  ///< connected components (the largest is used)
  /// Per graph node, where it hangs off the path (docs/deformation.md, "Side branches"): the path
  /// node it hangs from (itself on the path; -1 outside the largest component), its distance from
  /// there along the spanning tree, and whether it belongs to a side branch (a subtree of the
  /// path that reaches farther than the spur length; shorter spurs are bumps of the main part).
  std::vector<int> attachment;
  std::vector<double> hang;
  std::vector<char> in_branch;
};

/// The longest geodesic path through the graph's largest component (on its shortest-edge spanning
/// tree, so a loop is cut where the tree leaves it), or with `ends`, the path between the nodes
/// nearest the two points (world units, like VMTK's seed points); spurs shorter than
/// `spur_length` (world units) are not branches, and cycles no longer than it (the triangles of
/// 26-adjacent voxels) are not loops.
SkeletonPath main_path(const SkeletonGraph& graph, double spur_length,
                       const std::optional<std::pair<Vec3, Vec3>>& ends = std::nullopt);

/// What a path's end was taken to be, and where it ended.
struct PathEnd {
  enum class Kind {
    rounded,  ///< a cap: the end is the centre of its largest inscribed ball (a sphere fitted to it)
    flat,     ///< a flat end: the centre of its face
    open,     ///< an open boundary loop: its centre
    tip,      ///< where the surface ahead came as near as the surface around (no cap fitted)
    inner,    ///< not at a tip of the graph (an end chosen inside the structure): kept
  };
  Kind kind = Kind::tip;
  Vec3 point = Vec3::Zero();
  double radius = 0;  ///< the structure's inscribed radius at the end's base
};
const char* path_end_name(PathEnd::Kind kind);

/// Moves both ends of a path to the structure's ends (docs/skeletons.md, "Ends"): a rounded end to
/// its cap's centre, a flat end to its face's centre, an end near an open boundary loop to the
/// loop's centre. A flow skeleton stops short of the ends by most of the radius; thinning runs
/// into a cap and forks there. Ends not `at_tip` are left where they are.
/// @param mesh the structure's closed surface (an open one capped, as the flow's)
std::array<PathEnd, 2> extend_path_ends(std::vector<Vec3>& path, const TriangleMesh& mesh,
                                        const std::vector<OpenEnd>& open_ends = {},
                                        std::array<bool, 2> at_tip = {true, true});

/// How medial a skeleton path is (docs/skeletons.md, "The choice"): at points one voxel apart
/// (those at least half a voxel inside), `off_centre` is half the difference between the
/// surface straight away from the nearest surface point and the nearest (0 on the medial axis of
/// a tube), and `radius_spread` the inscribed radii's standard deviation over their median.
struct Medialness {
  double off_centre_mean = 0, off_centre_max = 0;  ///< world units
  double radius_spread = 0;
};

/// Distances from points to a surface, answered by an AABB tree built once (CGAL's, in
/// surface_query.cpp).
class SurfaceQuery {
 public:
  explicit SurfaceQuery(const TriangleMesh& mesh);
  ~SurfaceQuery();
  SurfaceQuery(const SurfaceQuery&) = delete;
  SurfaceQuery& operator=(const SurfaceQuery&) = delete;
  /// The distance to the nearest surface point: at a skeleton point, the radius of the
  /// structure's largest inscribed ball there (infinity for a surface without triangles).
  double distance(const Vec3& p) const;
  /// The nearest surface point (`p` itself for a surface without triangles).
  Vec3 closest(const Vec3& p) const;
  /// The distance from `p` along the unit `direction` to the first surface hit: infinity when
  /// the ray leaves without one.
  double ahead(const Vec3& p, const Vec3& direction) const;
  bool empty() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

Medialness medialness(const std::vector<Vec3>& path, const SurfaceQuery& surface, double voxel);

/// extend_path_ends with the surface's distance queries already built (`surface` of `mesh`).
std::array<PathEnd, 2> extend_path_ends(std::vector<Vec3>& path, const TriangleMesh& mesh,
                                        const SurfaceQuery& surface, const std::vector<OpenEnd>& open_ends,
                                        std::array<bool, 2> at_tip);

/// The median of the inscribed radii at 15 points equally spaced along a path: the structure's
/// typical radius there (the spur length is twice it).
double median_radius(const std::vector<Vec3>& path, const SurfaceQuery& surface);

/// Cubic B-spline subdivision of an open polygon with its end points kept: m points to 2m - 1,
/// vertex points (1, 6, 1)/8, edge points (1, 1)/2. As a matrix P, (2m - 1) × m.
Eigen::MatrixXd subdivision_matrix(int coarse);
/// The reverse (decomposition) filters of `subdivision_matrix(coarse)`: A, m × (2m - 1), the least-
/// squares inverse (A·P = I), and B, (2m - 1) × (2m - 1), the details it leaves (B·P = 0), so that
/// fine = P·(A·fine) + B·fine exactly (Samavati & Bartels' construction, with the boundary rows of
/// the open curve included).
std::pair<Eigen::MatrixXd, Eigen::MatrixXd> reverse_subdivision_filters(int coarse);

/// The smoothed skeleton curve (thesis section 4.1.3, Figure 4.5): the path resampled by arc length
/// to k·2^levels + 1 points about `sample_spacing` apart, `levels` reverse subdivisions, and the
/// cubic B-spline whose control polygon is what remains, its end points pinned to the path's (the
/// least-squares filters alone pull them inward by part of a sample).
NurbsCurve smooth_skeleton(const std::vector<Vec3>& path, double sample_spacing, int levels = 3);

/// Symmetric Hausdorff and mean distance between two polylines, both resampled by arc length at
/// `spacing` (distances to the other polyline's segments).
struct CurveDistance {
  double hausdorff = 0, mean = 0;
};
CurveDistance compare_polylines(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double spacing);

/// A polyline resampled at equal arc-length steps (`count` >= 2 points, both ends kept).
std::vector<Vec3> resample_polyline(const std::vector<Vec3>& line, int count);

/// Which skeleton a structure's curve comes from.
enum class SkeletonMethod {
  automatic,  ///< the thinning when a mask is given, else the flow
  thinning,   ///< Lee–Kashyap–Chu thinning of the mask (needs one)
  mcf,        ///< CGAL's mean curvature flow of the mesh
};

/// "thinning" or "mcf". @throw InputError (`field`) for anything else
SkeletonMethod parse_skeleton_method(const std::string& text, const std::string& source,
                                     const std::string& field);
/// "thinning" or "mcf" (automatic is never a result).
const char* skeleton_method_name(SkeletonMethod method);

/// How a structure's skeleton is found (docs/skeletons.md).
struct SkeletonOptions {
  SkeletonMethod method = SkeletonMethod::automatic;
  /// Both skeletons, compared: the flow runs even when the thinning is used (a mask is needed).
  bool cross_check = false;
  int levels = 3;  ///< reverse-subdivision levels of the smoothed curve
  McfParams mcf;
  double max_disagreement_voxels = 2;  ///< the cross-check warns above this Hausdorff distance
  /// End points chosen by the user (`structure.ends`, `skeleton --from --to`; world units): the
  /// skeleton runs between the graph nodes nearest them instead of along the longest path.
  std::optional<std::pair<Vec3, Vec3>> ends;
};

/// The skeleton of a structure as the deformation and `serpentine skeleton` take it: the
/// branchless path, ends extended, smoothed into a curve; with the cross-check, both skeletons.
struct StructureSkeleton {
  SkeletonPath path;  ///< the branchless path of the skeleton used (world units)
  NurbsCurve curve;   ///< its smoothed curve
  SkeletonMethod used = SkeletonMethod::mcf;
  double spur_length = 0;
  double voxel = 0;                                  ///< the unit of the agreement figures
  std::optional<McfResult> flow;                     ///< when the flow ran
  std::optional<SkeletonGraph> thinned;              ///< when the thinning ran
  std::optional<SkeletonPath> flow_path, thin_path;  ///< each one's branchless path, ends extended
  std::array<PathEnd, 2> ends{};                     ///< the used path's ends
  std::optional<Medialness> flow_medialness, thin_medialness;
  std::optional<CurveDistance> agreement;  ///< with the cross-check
  std::string reason;                      ///< why `used` was used
  std::vector<std::string> warnings;       ///< branches, loops, repairs, disagreement
};

/// The one skeleton sequence of the program (`run`, `deform` and `skeleton` alike): thinning of
/// `mask` and/or CGAL's flow of `mesh` as `options` ask; spurs are shorter than twice the median
/// inscribed radius along the longest path of the skeleton used (at least 3 `voxel`s); each path's
/// ends are moved to the structure's ends, and the used one smoothed. When both skeletons ran and
/// the method is automatic, the more medial one is used (`reason` says by how much).
/// @param mesh the structure's closed surface
/// @param mask its 0/1 mask (nullptr: a mesh alone; the flow is used)
/// @param voxel the unit of spurs and smoothing; 0 takes the flow's mean edge length
/// @param source named in errors
/// @throw InputError (naming `source`) for a skeleton of one point, a thinning without a mask, or
///        as mcf_skeleton
StructureSkeleton structure_skeleton(const TriangleMesh& mesh, const Volume* mask, double voxel,
                                     const std::string& source, const SkeletonOptions& options = {});

/// Skeleton graphs as OBJ lines ("v" and "l" records), one object each.
std::string skeleton_obj(const std::vector<std::pair<std::string, SkeletonGraph>>& graphs);

}  // namespace serpentine
