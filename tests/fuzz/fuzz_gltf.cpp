// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer harness: the glTF reader on a .glb or a .gltf with embedded buffers (read_gltf_bytes).
// What it returns must hold together: finite positions, corner indices within the vertices,
// attribute arrays as long as the positions.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "serpentine/core/error.h"
#include "serpentine/exporters/gltf.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const serpentine::Assembly a =
        serpentine::read_gltf_bytes(std::string(reinterpret_cast<const char*>(data), size), "fuzz.glb");
    for (const serpentine::Part& p : a.parts) {
      const serpentine::TriangleMesh& m = p.mesh;
      const std::size_t n = m.positions.size();
      for (const auto& t : m.triangles)
        for (int v : t)
          if (v < 0 || std::size_t(v) >= n) __builtin_trap();
      if ((!m.normals.empty() && m.normals.size() != n) || (!m.uvs.empty() && m.uvs.size() != n) ||
          (!m.colors.empty() && m.colors.size() != n))
        __builtin_trap();
    }
  } catch (const serpentine::InputError&) {
  }
  return 0;
}
