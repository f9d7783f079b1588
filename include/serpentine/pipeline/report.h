// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The report of an illustration as typed figures: what `run` writes as report.json
/// (docs/architecture.md, "The pipeline"). Domain code fills these structs; only report_json()
/// turns them into JSON.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "serpentine/core/geometry.h"
#include "serpentine/curve/metrics.h"
#include "serpentine/deform/deform.h"
#include "serpentine/model/tube.h"

namespace serpentine {

struct Assembly;

/// One part of an assembly, measured.
struct PartFigures {
  std::string name, material;
  std::size_t vertices = 0, triangles = 0;
  bool watertight = false;
  double volume = 0;  ///< signed, scene units cubed
};
/// Every part of `assembly`, measured.
std::vector<PartFigures> part_figures(const Assembly& assembly);

/// The report's `curve` object.
struct CurveFigures {
  int rows = 0, cols = 0;
  std::size_t path_nodes = 0;
  double total_turn_deg = 0;
  bool optimal = false;
  double length = 0;
  CurveMetrics metrics;
};

/// The report's `tube` object.
struct TubeFigures {
  ClearanceReport clearance;
  double shrink_factor = 1;
  std::vector<PartFigures> parts;
};

/// One surface of the report's `volume` object (`structure` or `context`).
struct VolumeFigures {
  std::string block;   ///< "structure" or "context"
  std::string volume;  ///< the file
  std::array<int, 3> dims{0, 0, 0};
  std::size_t mask_voxels = 0;
  std::vector<int> labels;
  int level = 0;
  double voxel_size = 0;
  std::size_t level_set_voxels = 0, triangles = 0;
  bool watertight = false;
};

/// One (section, layer) of a deformed volume structure.
struct DeformedSectionFigures {
  std::size_t section = 0;
  std::string layer;
  int level = 0;
  double voxel_size = 0, s0 = 0, s1 = 0, cap_scale = 1;
  GridDeformStats grid;
  double seconds = 0;
  std::size_t triangles = 0;
  bool watertight = false;
};

/// The report's `deformation` object: how the structure was laid along its sections.
struct DeformationFigures {
  double hausdorff_voxels = 0, mean_voxels = 0;  ///< grid against vertex deformation
  std::vector<FoldOver> fold_over;
  double voxel = 0;
  std::string source;  ///< the structure's file
  std::string skeleton_used;
  double skeleton_length = 0;
  int branches = 0, loops = 0;
  Vec3 skeleton_start{0, 0, 0}, skeleton_end{0, 0, 0};
  double target_s0 = 0, target_s1 = 0;
  Vec3 target_start{0, 0, 0}, target_tangent{0, 0, 0};
  bool attached = false;
  double stretch = 1, cross_scale = 1;
  bool preserve_volume = false;
  double roll_deg = 0, volume_ratio = 1, radius_max = 0;
  GridDeformStats whole_grid;  ///< the whole structure, for the agreement
  double grid_seconds = 0;
  std::size_t vertex_count = 0;
  double vertex_seconds = 0;
  /// A mesh structure: its parts vertex-deformed over sections [first, last].
  std::optional<std::pair<std::size_t, std::size_t>> mesh_sections;
  /// A mesh structure: its parts, components, the cut that lets it bend, what the fit did, and the
  /// fold checks of the result (flipped triangles, self-intersecting pairs before and after).
  struct MeshFigures {
    std::vector<std::string> parts;
    int components = 1;
    std::size_t rigid_vertices = 0;   ///< carried with a frame: other components, side branches
    std::size_t branch_vertices = 0;  ///< on side branches (rigid, or blended where they join)
    std::size_t far_vertices = 0;     ///< where the map folded, carried rigidly (or blended) instead
    std::size_t triangles_in = 0, triangles_out = 0;  ///< before and after the cut along the skeleton
    double max_edge = 0;                ///< the cut's spacing along the skeleton (0: no bend to follow)
    double scale = 1;                   ///< structure.scale, times what the fit shrank it by
    std::string fit;                    ///< "fail", "shrink" or "warn"
    int fit_rounds = 0;                 ///< deformations tried by the fit
    bool compared = true;               ///< deform.compare: the grid deformation ran
    bool intersections_counted = true;  ///< CGAL's test ran (the mesh was within its budget)
    FoldCheck folds;
  };
  std::optional<MeshFigures> mesh;
  std::vector<DeformedSectionFigures> sections;  ///< a volume structure's parts
  double prepare_seconds = 0, seconds = 0;
};

/// One layer of the cross-section image, and one swept part.
struct CrossSectionLayerFigures {
  std::string name, color;
  std::size_t pixels = 0;
  double outer_radius = 0;
};
struct SweptPartFigures {
  std::size_t section = 0;
  std::string layer;
  std::size_t voxels_sampled = 0, triangles = 0;
  bool watertight = false;
};
/// The report's `cross_section` object.
struct CrossSectionFigures {
  std::string image;
  int width = 0, height = 0;
  double pixel_size = 0, voxel_size = 0, roll_deg = 0;
  std::vector<CrossSectionLayerFigures> layers;
  std::vector<SweptPartFigures> parts;
  double seconds = 0;
};

/// The report's `render` object.
struct RenderFigures {
  int width = 0, height = 0, spp = 0;
  double seconds = 0;
  std::uint64_t rays = 0;
};

/// The whole report.
struct Report {
  std::string scene;
  CurveFigures curve;
  TubeFigures tube;
  std::vector<VolumeFigures> volume;  ///< the volume stage's surfaces (none: null in JSON)
  std::optional<DeformationFigures> deformation;
  std::optional<CrossSectionFigures> cross_section;
  std::size_t parts = 0, vertices = 0, triangles = 0;
  std::optional<RenderFigures> render;
  std::vector<std::pair<std::string, double>> timings;  ///< seconds per step, in order
  std::vector<std::string> files;                       ///< the files written, report.json last

  /// Sets (or replaces) one timing.
  void time(const std::string& step, double seconds);
};

/// report.json's text (two-space indents, keys sorted, a final newline).
std::string report_json(const Report& report);

}  // namespace serpentine
