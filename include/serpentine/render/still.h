// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Ray-traced stills with Embree 3: base colours from the materials, three directional lights (two
/// casting shadows), ambient occlusion, stratified anti-aliasing, and the looks of core/look.h (ink
/// outlines, depth cueing, a shadow-catching ground). Deterministic for a fixed seed, whatever the
/// number of threads.

#include <cstdint>
#include <optional>

#include "serpentine/core/assembly.h"
#include "serpentine/core/image.h"
#include "serpentine/core/look.h"

namespace serpentine {

class Progress;

/// How a still is rendered.
struct StillOptions {
  int width = 0, height = 0;  ///< pixels; 0 takes the assembly's image size
  int spp = 16;               ///< samples per pixel, stratified on a ceil(sqrt(spp))^2 grid
  std::uint32_t seed = 1;     ///< the only source of randomness
  std::optional<Color> background = Color{1, 1, 1, 1};  ///< linear; nullopt renders transparent
  double ambient_occlusion = 1.0;                       ///< strength of the AO term in [0, 1]
  double light_radius_deg = 4;  ///< angular radius of each light: soft shadow edges (0: hard)
  /// Occlusion and shadow rays stratified over each pixel's samples (docs/architecture.md, "Lights");
  /// false draws them independently, as the first release did (for comparison).
  bool stratified = true;
  Look look;  ///< outlines, depth cueing, ground; all off by default
};

/// Counters of one render.
struct StillStats {
  double seconds = 0;
  std::uint64_t rays = 0;  ///< primary, shadow and occlusion rays
  std::size_t triangles = 0;
};

/// Renders `assembly` from its camera. Its polylines (`Assembly::lines`) are not drawn.
/// @throw InputError (fields `size`, `spp`, `outline`, `crease_deg`, `depth_cue`, `ground`) for a bad
/// option; InternalError when Embree fails
RgbaImage render_still(const Assembly& assembly, const StillOptions& options, StillStats* stats = nullptr,
                       Progress* progress = nullptr);

}  // namespace serpentine
