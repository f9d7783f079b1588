// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The scene file (docs/scene.md): camera, image, curve, sections and outputs.
/// Every field is validated; unknown keys are an error.

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "serpentine/core/camera.h"
#include "serpentine/core/look.h"
#include "serpentine/core/mesh.h"
#include "serpentine/curve/snaking_curve.h"

namespace serpentine {

/// The focal cap at the end of a section: an enlarged cross-section facing the viewer.
struct CapParams {
  double scale = 1.6;    ///< cap radius / tube radius, >= 1
  double tilt_deg = 25;  ///< tilt of the cap towards the viewer, degrees in [0, 90]
};

/// One concentric layer of a nested tube (the coaxial cable of Figures 6.12–6.14).
struct LayerParams {
  std::string name;
  double radius = 1;  ///< world units, > 0; layers are listed outermost first, radii decreasing
  Material material;
};

/// What fills a section (`sections[].source`).
enum class SectionSource {
  tube,       ///< a generalized cylinder
  structure,  ///< the scene's structure, deformed along the curve (structure sections follow one another)
  image,      ///< the scene's cross_section image swept along the curve
};

/// What happens when tubes would fold or touch (`tube.on_overlap`).
enum class OverlapPolicy {
  fail,    ///< an InputError
  shrink,  ///< scale all radii until they clear
  warn,    ///< log and build anyway
};

/// A sculpting tool (`sculpt.strokes[].tool`; thesis chapter 5).
enum class StrokeTool { drill, peel, laser };

/// Which skeleton the structure's curve comes from (`deform.skeleton`).
enum class SkeletonChoice {
  automatic,  ///< thinning for a volume, the flow for a mesh
  thinning,
  mcf,
};

/// One section of the curve (docs/scene.md, `sections`): a tube, the structure or an image sweep.
struct SectionParams {
  double length = 1;  ///< relative arc length (> 0); normalized over all sections
  SectionSource source = SectionSource::tube;
  std::optional<int> level;    ///< structure: the pyramid level (default: finest nearest the viewer)
  double radius = 14;          ///< tube radius when the scene has no layers, world units, > 0
  std::optional<Color> color;  ///< colour when the scene has no layers
  std::optional<int> strip;    ///< outer layers removed here (default: the section's index)
  CapParams cap;
};

/// How tubes are tessellated and what happens when they would fold or touch.
struct TubeParams {
  int segments = 48;  ///< vertices around each ring
  OverlapPolicy on_overlap = OverlapPolicy::fail;
};

/// Which files `run` writes.
struct OutputParams {
  bool gltf = true, glb = true, obj = true;
  bool still = true;  ///< ray-traced PNG
  int spp = 16;       ///< still: samples per pixel
  int width = 0;      ///< still: pixels across (0: the scene's image; the height keeps its aspect)
  bool fit = true;    ///< still: "fit" narrows the camera's field of view around what was built; "scene"
  bool up_from_camera = true;  ///< `output.up`: "camera" turns the camera's up to +Y in the files
  /// still: outlines, depth cueing, ground (`output.still.outline`, `crease_deg`, `depth_cue`,
  /// `ground`); the outline's width is in pixels of the scene's image, scaled with `width`
  Look look;
};

/// What `true` asks of a look (`output.still.outline: true`, ...).
constexpr double kDefaultOutlinePx = 1.5, kDefaultDepthCue = 0.6, kDefaultGround = 0.5;

/// A surface from a volume: the scene's `structure` (the focal structure) or `context` block. File
/// paths are resolved against the scene file's directory when parsed.
struct VolumeSurfaceParams {
  std::string volume;  ///< intensities, or labels alone
  std::string mesh;    ///< an existing mesh instead of a volume (a context mesh is kept in place)
  /// the mesh's unit, millimetres per file unit (`structure.units`, `context.units`: mm 1, cm 10, m 1000, in
  /// 25.4); 0: the format's own (glTF is metres by its specification; OBJ, PLY, OFF, STL millimetres)
  double mesh_mm_per_unit = 0;
  std::optional<std::pair<Vec3, Vec3>> axis;  ///< structure: a straight skeleton from, to (world)
  /// structure: the skeleton between the nodes nearest these two points (world; docs/skeletons.md)
  std::optional<std::pair<Vec3, Vec3>> ends;
  /// structure: the glTF node (or OBJ object or group) to lay along the curve, with what is under
  /// it; the asset's other parts stay in place as context. Empty: the whole asset.
  std::string node;
  double scale = 1;                 ///< structure: its thickness about its skeleton, multiplied
  std::string label_file;           ///< labels on the same grid (empty: none)
  std::string label_table;          ///< label names and colours (empty: none)
  std::vector<std::string> labels;  ///< ids or names
  std::optional<std::pair<double, double>> range;  ///< or intensities in [lo, hi]
  std::optional<double> iso;                       ///< or intensities >= iso
  std::optional<std::array<double, 6>> box;        ///< x0, y0, z0, x1, y1, z1
  bool box_voxels = false;                         ///< box in voxel indices (box_units "voxels")
  int level = 0;                                   ///< pyramid level (context: the downsampling)
  double voxel_size = 0;                           ///< level-set voxel size, 0: smallest spacing
  int smoothing = 1;                               ///< level-set smoothing passes
  double adaptivity = 0;                           ///< volume-to-mesh adaptivity
  std::optional<Color> color;                      ///< default: the label table's, else a tissue tone
  double opacity = 1;  ///< alpha of the material: the context defaults to 0.3, seen through
};

/// One sculpting stroke (thesis chapter 5).
struct SculptStrokeParams {
  StrokeTool tool = StrokeTool::drill;
  Vec2 center{0, 0};          ///< drill, peel: image position of the tool mask's centre, pixels
  std::vector<Vec2> path;     ///< laser: the stroke's polyline, pixels
  std::vector<Vec2> polygon;  ///< drill, peel: a polygon mask instead of the circle, pixels
  double radius_px = 20;      ///< the tool mask's radius, pixels
  double depth = 20;          ///< world units past the first surface
  double layer_spacing = 0;   ///< between point layers; 0: half the kernel radius
};

/// The scene's `sculpt` block: strokes applied in order to a label volume, under a constraint.
struct SculptParams {
  std::string volume;  ///< the label volume (default: the context's, else the structure's labels)
  std::vector<int> forbidden, only;
  std::vector<int> background{0};  ///< labels of empty space: the drill passes through them
  double radius = 2, threshold = 0.5, cutoff = 0.05;
  std::string grid;   ///< a saved sculpt.vdb to start from (empty: none)
  int smoothing = 1;  ///< level-set smoothing passes of the context near what was removed
  std::vector<SculptStrokeParams> strokes;
};

/// The scene's `deform` block: how the structure is laid along its sections of the curve.
struct DeformParams {
  bool attach = true;            ///< the curve starts at the skeleton's end, along its tangent
  bool reverse = false;          ///< take the skeleton from its other end
  bool preserve_volume = false;  ///< scale the cross-section by 1/sqrt(stretch)
  double roll_deg = 0;           ///< twist about the curve over the structure's stretch
  SkeletonChoice skeleton = SkeletonChoice::automatic;
  int levels = 3;  ///< reverse-subdivision levels of the skeleton
  /// A mesh structure that would fold or cut through itself: stop, shrink it until it does not,
  /// or build it anyway with a warning (`deform.fit`).
  OverlapPolicy fit = OverlapPolicy::shrink;
  bool compare = true;  ///< a mesh structure: also deform its level set and compare (`deform.compare`)
  /// Each of structure.labels (outermost first) its own part, structure section j showing them
  /// from its j-th (or its strip) inward: nested labels stripped one per section.
  bool strip_labels = false;
};

/// The scene's `cross_section` block: the 2D image that sections of source "image" sweep.
struct CrossSectionParams {
  std::string image;      ///< a PNG, resolved against the scene file's directory
  double pixel_size = 0;  ///< world units per pixel, > 0
  double voxel_size = 0;  ///< of the swept level sets (0: the pixel size)
  double roll_deg = 0;    ///< twist about the curve over the image sections (stranded wires)
  double adaptivity = 0;  ///< volume-to-mesh adaptivity of the swept layers, 0 to 1
};

/// A parsed scene.
struct Scene {
  std::string source;  ///< the file it came from (for error messages)
  Camera camera;
  ImageSize image;
  CurveParams curve;
  std::vector<LayerParams> layers;  ///< outermost first; empty for plain tubes
  std::vector<SectionParams> sections;
  TubeParams tube;
  OutputParams output;
  std::optional<VolumeSurfaceParams> structure;  ///< the focal structure, from a volume
  std::optional<VolumeSurfaceParams> context;    ///< the context around it
  std::optional<SculptParams> sculpt;            ///< material removed from the context
  DeformParams deform;
  std::optional<CrossSectionParams> cross_section;

  /// Whether any section's source is `kind`.
  bool has_sections(SectionSource kind) const;

  /// Relative section lengths, in order.
  std::vector<double> section_lengths() const;
};

/// Parses scene JSON text. @param source names the text in errors (a file path).
/// @throw InputError `<source>: <field>: <expected>` for malformed JSON, wrong types, values out of
///        range and unknown keys
Scene parse_scene(const std::string& text, const std::string& source);

/// The min-turn path of the scene's grid; errors name the scene file and the `curve.` field.
/// @throw InputError, InfeasibleError
PathResult solve_scene_path(const Scene& scene, Progress* progress = nullptr);

/// The scene's snaking curve along `path` (solve_scene_path's), built with `params` (the scene's
/// curve block, or that block with the start attached to a structure); errors name the scene file
/// and the `curve.`/`sections` field. @throw InputError
SnakingCurve make_scene_curve(const Scene& scene, const CurveParams& params, const PathResult& path);

/// solve_scene_path, then make_scene_curve with the scene's own curve block.
SnakingCurve make_scene_curve(const Scene& scene, Progress* progress = nullptr);

/// Every field the parser accepts, as dotted paths (`curve.depth.spacing`, `sections[].cap.scale`):
/// docs/scene.md is tested against this list.
std::vector<std::string> scene_fields();

/// Reads and parses a scene file. @throw InputError as parse_scene, or when it cannot be read
Scene load_scene(const std::filesystem::path& path);

}  // namespace serpentine
