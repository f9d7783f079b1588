// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// From a scene and its snaking curve to the assembly the exporters write: the tube of every
/// section (its layers, stripped one per section when the scene has layers), and the curve itself.

#include "serpentine/core/assembly.h"
#include "serpentine/model/scene.h"
#include "serpentine/model/tube.h"

namespace serpentine {

/// The assembly and what the clearance check found.
struct TubeAssembly {
  Assembly assembly;
  std::vector<TubeSection> sections;  ///< as built (after any shrinking)
  ClearanceReport clearance;          ///< of the tubes as built
  double shrink_factor = 1;           ///< applied to every radius (1 unless on_overlap = "shrink")
};

/// The scene's sections as tube sections along `curve` (world units).
std::vector<TubeSection> tube_sections(const Scene& scene, const SnakingCurve& curve);

/// Builds every section's tube and the curve line, applying `scene.tube.on_overlap`:
/// "fail" throws when the tubes would fold or touch, "shrink" scales all radii until they clear,
/// "warn" logs and builds anyway.
/// @throw InputError (`<scene>: sections: ...`) when the tubes do not clear and on_overlap is "fail"
TubeAssembly make_tube_assembly(const Scene& scene, const SnakingCurve& curve);

}  // namespace serpentine
