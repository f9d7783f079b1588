// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The scene pipeline as a library (docs/architecture.md, "The pipeline"): a scene in, a typed
/// Illustration out (the assembly of parts with materials, the curve, the level sets and the
/// report), with nothing written; then the Illustration as the set of files `run` writes.
/// \code
///   const Scene scene = load_scene("samples/demo_coax.json");
///   const Illustration ill = build_illustration(scene);
///   illustration_files(ill, "out/demo", "demo").commit();
/// \endcode

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "serpentine/core/assembly.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/image.h"
#include "serpentine/curve/metrics.h"
#include "serpentine/model/scene.h"
#include "serpentine/pipeline/report.h"
#include "serpentine/volume/level_set.h"

namespace serpentine {

class Progress;

/// What build_illustration() builds of a scene.
struct BuildOptions {
  /// The deform stage alone: the structure's sections, the curve and the camera, without tubes,
  /// context or sculpting (`serpentine deform`).
  bool deform_only = false;
};

/// An illustration built from a scene, in memory.
struct Illustration {
  /// Every part with its material, the curve line, the camera (the scene's, its field of view
  /// narrowed around what was built when `output.still.frame` is "fit") and the image size.
  Assembly assembly;
  Camera layout_camera;         ///< the scene's camera, which laid the curve out (path.svg)
  SnakingCurve curve;           ///< the snaking curve the parts follow
  CurveMetrics metrics;         ///< of the curve under the scene's camera
  OutputParams output;          ///< which files the scene asks for
  std::vector<LevelSet> grids;  ///< the level sets written to the .vdb (surfaces, sections)
  /// The whole deformed structure by each method (the agreement's two surfaces), when deformed.
  std::optional<TriangleMesh> deformed_grid, deformed_vertices;
  Report report;  ///< the figures; render, files and the export/render timings are filled on writing
};

/// Warns, naming the scene file, of each cap of `curve` that does not face the eye, and why.
void warn_caps(const std::string& scene_file, const SnakingCurve& curve, const CurveMetrics& metrics);

/// Builds every part of `scene`: the path (solved once), the structure's skeleton and the curve
/// attached to it, the tubes, the deformed structure, the swept cross-section, the sculpted context
/// and the volume surfaces. Writes nothing.
/// @param progress one display for the path search (nullptr: none)
/// @throw InputError, InfeasibleError for bad input (naming the scene file)
Illustration build_illustration(const Scene& scene, const BuildOptions& options = {},
                                Progress* progress = nullptr);

/// Which model files to queue.
struct ModelFormats {
  bool gltf = false, glb = false, obj = false;
};

/// Queues DIR/STEM.gltf + STEM.bin, STEM.glb and STEM.obj + STEM.mtl (as `formats` asks) into `out`.
/// @param glb the GLB bytes when the caller already has them (empty: encoded here)
void add_model_files(OutputSet& out, const Assembly& assembly, const std::filesystem::path& dir,
                     const std::string& stem, const ModelFormats& formats, const std::string& glb = "");

/// The still of an illustration, ray-traced from its GLB bytes as written (so the picture shows
/// what a viewer of the file sees). @param stats filled when given
RgbaImage render_illustration(const Illustration& illustration, int width, int height, int spp,
                              RenderFigures* stats = nullptr, Progress* progress = nullptr);

/// The files of `run`, queued (commit() writes them all or none): DIR/BASE.gltf + .bin, .glb,
/// .obj + .mtl, .png (the still), .vdb, path.svg, deformed_grid.obj and deformed_vertices.obj,
/// report.json, as the scene's output block asks. The still is rendered here.
OutputSet illustration_files(const Illustration& illustration, const std::filesystem::path& dir,
                             const std::string& base);

}  // namespace serpentine
