// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The whole job of `run` and `demo`: curve, tubes, glTF/GLB, OBJ/MTL, still, SVG and report,
// all written together or not at all.
#include <filesystem>
#include <memory>
#include <string>

#include "serpentine/core/assembly.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/model/scene.h"
#include "serpentine/sculpt/sculpt.h"
#include "serpentine/volume/surface.h"

namespace serpentine::cli {

/// Which model files to queue.
struct ModelFormats {
  bool gltf = false, glb = false, obj = false;
};

/// Queues DIR/STEM.gltf + STEM.bin, STEM.glb and STEM.obj + STEM.mtl (as `formats` asks) into `out`.
/// @param glb the GLB bytes when the caller already has them (empty: written here)
void add_model_files(OutputSet& out, const Assembly& assembly, const std::filesystem::path& dir,
                     const std::string& stem, const ModelFormats& formats, const std::string& glb = "");

/// The volume stage's spec for a scene's `structure` or `context` block.
SurfaceSpec surface_spec(const VolumeSurfaceParams& params);

/// The default colours of volume surfaces (linear): a structure's red, a context's bone.
constexpr Color kStructureColor{0.78, 0.22, 0.18, 1};
constexpr Color kContextColor{0.86, 0.8, 0.72, 1};

/// A surface as an assembly part: named `name`, or after its label when it is one label of a table,
/// coloured by `color`, else the label table's colour, else `fallback`.
Part surface_part(const Surface& surface, const std::string& name, const std::optional<Color>& color,
                  const Color& fallback);

/// The scene's sculpt block applied, stroke after stroke, to its label volume.
struct SculptResult {
  std::unique_ptr<Volume> labels;  ///< the label volume sculpted (never modified; grid points at it)
  SculptGrid grid;                 ///< the sculpting volume
  Volume removed;                  ///< 0/1 on the label volume's grid
  std::size_t points = 0;
  int smoothing = 0;  ///< the scene's sculpt.smoothing
  /// Makes `spec` (the context's) mesh what is left after the cut, smoothed near it.
  void cut(SurfaceSpec& spec) const {
    spec.removed = &removed;
    spec.removed_smoothing = smoothing;
  }
};
SculptResult apply_sculpt(const Scene& scene);

/// Runs `scene` and writes DIR/<base>.gltf (+ .bin), .glb, .obj (+ .mtl), .png, path.svg and
/// report.json, as the scene's `output` block asks.
/// @param deform_only the deform stage alone: the structure's sections, the curve and the still,
///        without tubes, context or sculpting
void run_scene(const Scene& scene, const std::filesystem::path& dir, const std::string& base,
               bool deform_only = false);

/// The built-in demo scene (samples/demo_coax.json, compiled in).
const char* demo_scene_text();

}  // namespace serpentine::cli
