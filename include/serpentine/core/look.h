// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The illustration looks a still can have (docs/architecture.md, "Looks"): ink outlines, depth
/// cueing and a ground that shows only shadows. Every one is off by default.

namespace serpentine {

/// The widest outline, in pixels, that the scene, `render --outline` and the renderer accept.
constexpr double kMaxOutlinePx = 16;

/// The looks of a still; the scene's `output.still` block sets them (docs/scene.md).
struct Look {
  /// Ink lines of this width in pixels along silhouettes (where a surface meets the background,
  /// another part or a farther stretch of itself), 0.6 of it along creases; 0 draws none.
  double outline_px = 0;
  /// Normals further apart than this many degrees make a crease line (Blender's Freestyle draws
  /// creases at a dihedral angle under 134.43 degrees, normals 45.57 degrees apart); 180: none.
  double crease_deg = 45;
  /// In [0, 1]: how far the farthest surface fades toward the background, the nearest not at all,
  /// linearly in view depth between the two; 0: no depth cueing.
  double depth_cue = 0;
  /// In [0, 1]: the darkness of full shadow on a ground below the assembly (across the camera's
  /// `up`, through the assembly's lowest point) that shows only the shadows of the shadow-casting
  /// lights and the contact occlusion it catches; 0: no ground.
  double ground = 0;
};

}  // namespace serpentine
