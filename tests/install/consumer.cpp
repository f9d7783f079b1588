// SPDX-License-Identifier: GPL-3.0-or-later
// Builds the illustration of a scene file with the installed library and prints its part count
// and triangle count: `consumer SCENE` (exit 2 with one line on bad input).
#include <cstdio>

#include "serpentine/core/error.h"
#include "serpentine/model/scene.h"
#include "serpentine/pipeline/illustration.h"

int main(int argc, char** argv) {
  if (argc != 2) return std::fprintf(stderr, "usage: consumer SCENE\n"), 2;
  try {
    serpentine::Scene scene = serpentine::load_scene(argv[1]);
    scene.output.still = false;
    const serpentine::Illustration ill = serpentine::build_illustration(scene);
    std::printf("%zu parts, %zu triangles\n", ill.assembly.parts.size(), ill.assembly.triangle_count());
  } catch (const serpentine::InputError& e) {
    return std::fprintf(stderr, "consumer: error: %s\n", e.what()), 2;
  }
  return 0;
}
