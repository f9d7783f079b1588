// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// What the glTF and the OBJ readers share (private to the io target): part names made unique as
// Blender makes them, the type of an encoded image told by its first bytes, and the camera of a
// file without one.

#include <fmt/format.h>

#include <cstdint>
#include <map>
#include <string>

#include "serpentine/core/assembly.h"

namespace serpentine {

/// The camera of a file that has none: looking down -Z at the centre of the bounds, from 1.5 of
/// their diagonal away, +Y up (render's "from +Z framing the model").
inline void frame_from_z(Assembly& a) {
  const auto [lo, hi] = a.bounds();
  a.camera.look_at = (lo + hi) / 2;
  a.camera.position = a.camera.look_at + Vec3(0, 0, 1.5 * (hi - lo).norm());
  a.camera.up = {0, 1, 0};
}

/// `name`, or Blender's "name.001", "name.002", ... when an earlier part took it.
inline std::string unique_part_name(const std::string& name, std::map<std::string, int>& taken) {
  std::string candidate = name;
  for (int n = 1; taken.count(candidate); ++n) candidate = fmt::format("{}.{:03}", name, n);
  taken[candidate] = 1;
  return candidate;
}

/// "image/png" or "image/jpeg" by the image's signature, else empty (not an image glTF carries).
inline std::string encoded_image_type(const std::string& bytes) {
  if (bytes.size() >= 8 && bytes.compare(1, 3, "PNG") == 0) return "image/png";
  if (bytes.size() >= 3 && std::uint8_t(bytes[0]) == 0xFF && std::uint8_t(bytes[1]) == 0xD8)
    return "image/jpeg";
  return "";
}

}  // namespace serpentine
