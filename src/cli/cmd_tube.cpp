// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine tube: the tube models of a scene alone.
#include <memory>

#include "command.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/model/assembly.h"
#include "serpentine/pipeline/illustration.h"
#include "serpentine/pipeline/steps.h"

namespace serpentine::cli {
namespace {

struct TubeOptionsCli {
  std::string scene, out;
};

void run_tube(const TubeOptionsCli& o) {
  const std::filesystem::path out(o.out);
  const std::string ext = out.extension().string();
  if (ext != ".obj" && ext != ".glb" && ext != ".gltf")
    throw InputError("command line", "--output",
                     "a file ending in .obj, .glb or .gltf expected, got '" + o.out + "'");
  const Scene scene = load_scene(o.scene);
  const TubeAssembly tubes = [&] {
    const Activity shown("tubes");
    return make_tube_assembly(scene, make_scene_curve(scene));
  }();
  logger().info("{} parts, {} triangles; clearance: {}", tubes.assembly.parts.size(),
                tubes.assembly.triangle_count(), tubes.clearance.describe());
  OutputSet files;
  add_model_files(files, tubes.assembly, out.parent_path(), out.stem().string(),
                  {ext == ".gltf", ext == ".glb", ext == ".obj"});
  files.commit();
  for (const auto& p : files.paths()) logger().info("wrote {}", p.string());
}

}  // namespace

CommandSpec tube_command() {
  return {
      "tube", "the tube models of a scene alone, as OBJ, glTF or GLB", [](CLI::App& sub) {
        auto o = std::make_shared<TubeOptionsCli>();
        sub.footer(
            "Builds the snaking curve of SCENE and sweeps a generalized cylinder along it, section by "
            "section: "
            "rotation-minimizing frames, the radius of each section (or its nested layers, the outermost "
            "stripped in each following section), rings spaced for the curvature, UVs (u around, v along the "
            "arc length), normals, and a focal cap at each section's end, flared and tilted toward the "
            "viewer. "
            "Every part is a closed, manifold mesh. Tubes that would fold over at a bend or touch another "
            "row "
            "of the snake stop the command unless the scene's tube.on_overlap says \"shrink\" or \"warn\". "
            "OUT's extension picks the format: .obj (+ .mtl), .gltf (+ .bin) or .glb, in metres.");
        sub.add_option("SCENE", o->scene, "scene file (JSON, docs/scene.md)")->required()->type_name("FILE");
        sub.add_option("-o,--output", o->out, "output file: .obj, .gltf or .glb")
            ->check(non_empty_path())
            ->required()
            ->type_name("OUT");
        return [o] { run_tube(*o); };
      }};
}

}  // namespace serpentine::cli
