// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The steps build_illustration() runs, each on its own inputs (docs/architecture.md): volume
/// surfaces and their parts, the sculpt strokes, the structure prepared and laid along its
/// sections, and the cross-section image swept along its sections.

#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "serpentine/core/assembly.h"
#include "serpentine/deform/deform.h"
#include "serpentine/model/scene.h"
#include "serpentine/pipeline/report.h"
#include "serpentine/sculpt/sculpt.h"
#include "serpentine/skeleton/skeleton.h"
#include "serpentine/volume/surface.h"

namespace serpentine {

/// The default colours of volume surfaces (linear): a structure's red, a context's bone.
constexpr Color kStructureColor{0.78, 0.22, 0.18, 1};
constexpr Color kContextColor{0.86, 0.8, 0.72, 1};

/// The volume stage's spec for a scene's `structure` or `context` block.
SurfaceSpec surface_spec(const VolumeSurfaceParams& params);

/// The material of label `id` in `table`: named and coloured after it (its sRGB colour made
/// linear), else `fallback` unchanged. The one label-to-material rule of every step.
Material label_material(const LabelTable& table, int id, const Material& fallback);

/// A surface as an assembly part: named `name`, or after its label when it is one label of a table,
/// coloured by `color`, else the label table's colour, else `fallback`.
Part surface_part(const Surface& surface, const std::string& name, const std::optional<Color>& color,
                  const Color& fallback);

/// A sculpt block applied, stroke after stroke, to its label volume.
struct SculptResult {
  std::unique_ptr<Volume> labels;  ///< the label volume sculpted (never modified; grid points at it)
  SculptGrid grid;                 ///< the sculpting volume
  Volume removed;                  ///< 0/1 on the label volume's grid
  std::size_t points = 0;
  int smoothing = 0;  ///< the block's smoothing
  /// Makes `spec` (the context's) mesh what is left after the cut, smoothed near it.
  void cut(SurfaceSpec& spec) const {
    spec.removed = &removed;
    spec.removed_smoothing = smoothing;
  }
};
/// The strokes of `sculpt` under `camera` and `image`. @throw InputError naming the label volume
SculptResult apply_sculpt(const SculptParams& sculpt, const Camera& camera, const ImageSize& image);

/// The context before and after the cut of `sculpted`, with the structure (meshed once: the
/// constraint keeps it) under the scene's camera: what `serpentine sculpt` renders.
/// @pre scene.context
std::pair<Assembly, Assembly> sculpt_before_after(const Scene& scene, const SculptResult& sculpted);

/// A mesh file's parts in scene millimetres: glTF read as metres, the others in `mm_per_unit`
/// (0: millimetres). @throw InputError naming the file
Assembly read_scene_mesh(const std::string& path, double mm_per_unit);

/// The structure in its original place, ready to be laid along the curve.
struct StructureSource {
  bool is_mesh = false;
  TriangleMesh mesh;              ///< level 0 (a volume's), or the user's parts merged (seams kept)
  std::vector<Part> parts;        ///< a mesh structure's parts as they came (seams, materials, names)
  std::vector<Texture> textures;  ///< the textures their materials index
  std::vector<Part> context;      ///< the asset's parts structure.node did not pick, in place
  /// Per vertex of `parts` (in order): its connected component, 0 the largest (the skeleton's).
  std::vector<int> component;
  int components = 1;
  /// Per vertex of `parts`, when it lies on a side branch of the skeleton (docs/deformation.md,
  /// "Side branches"): the flow graph's node it hangs from on the main path, and how far out (the
  /// node's distance from there); -1 for the main part and the other components.
  std::vector<std::pair<int, double>> branch;
  std::size_t branch_vertices = 0;
  LevelSet level_set;       ///< level 0, or the mesh's
  double voxel = 1;         ///< the level-0 voxel, the unit of the agreement
  NurbsCurve skeleton;      ///< the smoothed skeleton, oriented start → end as it is laid
  StructureSkeleton found;  ///< what the skeleton stage found (empty for a straight axis)
  std::vector<int> label_ids;
  LabelTable table;
  double seconds = 0;
};

/// Meshes the structure and finds its skeleton (structure_skeleton, the one skeleton sequence).
/// Of the skeleton's two ends the one whose tangent heads more toward `next_node` (the curve's
/// second node) starts, unless `deform.reverse` says otherwise.
/// @param scene_file names the scene in errors and warnings
StructureSource prepare_structure(const VolumeSurfaceParams& structure, const DeformParams& deform,
                                  const std::string& scene_file, const Vec3& next_node);

/// The index of the first and last section whose source is the structure (they follow one another).
std::pair<std::size_t, std::size_t> structure_sections(const std::vector<SectionParams>& sections);

/// `curve` with its start at the skeleton's start, along its tangent, when `deform.attach` and the
/// first section is the structure's; else `curve` unchanged.
CurveParams attached_curve(const CurveParams& curve, const std::vector<SectionParams>& sections,
                           const DeformParams& deform, const StructureSource& source);

/// The structure deformed.
struct DeformedStructure {
  std::vector<Part> parts;      ///< one per structure section and layer (a mesh structure: one in all)
  std::vector<LevelSet> grids;  ///< the sections' deformed level sets
  TriangleMesh grid_mesh;       ///< the whole structure by the grid deformation
  TriangleMesh vertex_mesh;     ///< and by the vertex deformation
  DeformationFigures report;    ///< the report's `deformation` object
};

/// Lays `source` along its sections of `curve` both ways (grid and vertices), compares them, and
/// builds each section's part at its pyramid level with its focal cap.
/// @throw InputError naming `scene_file` (e.g. a section's strip past the structure's labels)
DeformedStructure deform_structure(const StructureSource& source, const SnakingCurve& curve,
                                   const std::vector<SectionParams>& sections,
                                   const VolumeSurfaceParams& structure, const DeformParams& deform,
                                   const std::string& scene_file);

/// The sections whose source is "image": the cross-section image swept along the curve, one part
/// per layer left (a section strips its index among the image sections, or its `strip`).
struct SweptSections {
  std::vector<Part> parts;
  std::vector<LevelSet> grids;
  CrossSectionFigures report;  ///< the report's `cross_section` object
};

/// @param layers the scene's layers (names and materials), or empty: named and coloured after the image
SweptSections sweep_image_sections(const CrossSectionParams& cross_section,
                                   const std::vector<LayerParams>& layers,
                                   const std::vector<SectionParams>& sections, const SnakingCurve& curve,
                                   const std::string& scene_file);

/// The cap profile of a section [s0, s1] at arc length s: 1, widening smoothly to `scale` over
/// the section's last quarter (1 outside the section). Shared by deformed and swept sections.
double focal_cap(double s, double s0, double s1, double scale);

}  // namespace serpentine
