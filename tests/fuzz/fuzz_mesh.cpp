// SPDX-License-Identifier: GPL-3.0-or-later
// libFuzzer harness: the mesh readers (OBJ by tinyobjloader, OFF, PLY and STL by OpenMesh, each
// after our own checks), built once per format with SERPENTINE_FUZZ_EXT (".obj", ...). The readers
// take paths, so each input is written to a scratch file first. What they return must hold
// together: finite positions, corner indices within the vertices.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>

#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/exporters/mesh_read.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string path = "/tmp/serpentine-fuzz-" + std::to_string(::getpid()) + SERPENTINE_FUZZ_EXT;
  static const struct Scratch {
    Scratch() { serpentine::logger().set_level(spdlog::level::off); }  // warnings are expected here
    ~Scratch() { ::unlink(path.c_str()); }                             // gone when the fuzzer exits
  } scratch;
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), std::streamsize(size));
  }
  try {
    const serpentine::Assembly a = serpentine::read_mesh_asset(path);
    for (const serpentine::Part& p : a.parts) {
      for (const auto& v : p.mesh.positions)
        if (!v.allFinite()) __builtin_trap();
      for (const auto& t : p.mesh.triangles)
        for (int v : t)
          if (v < 0 || std::size_t(v) >= p.mesh.positions.size()) __builtin_trap();
    }
  } catch (const serpentine::InputError&) {
  }
  return 0;
}
