// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine deform: the deform stage alone, on a scene's structure sections.
#include <memory>

#include "command.h"
#include "pipeline.h"

namespace serpentine::cli {
namespace {

struct DeformOptionsCli {
  std::string scene, out, name;
};

}  // namespace

CommandSpec deform_command() {
  return {
      "deform", "lay a scene's structure along its snaking curve: grid and vertex deformation",
      [](CLI::App& sub) {
        auto o = std::make_shared<DeformOptionsCli>();
        sub.footer(
            "Meshes the scene's structure (a volume's labels, range or iso-value, or an existing mesh: OBJ, "
            "PLY, OFF, STL, glTF), finds its skeleton (thinning for a volume, the mean curvature flow for a "
            "mesh, or the straight structure.axis), starts the snaking curve at the skeleton's end along its "
            "tangent (deform.attach), and maps the structure onto the sections whose source is \"structure\" "
            "by arc length and rotation-minimizing frames: its level set by inverse mapping, its mesh "
            "vertex by vertex. Each section takes its pyramid level (finest nearest the viewer) and ends in "
            "a focal cap. Writes DIR/NAME.gltf + .bin, NAME.glb, NAME.obj + .mtl, NAME.vdb (the deformed "
            "sections' level sets), NAME.png, deformed_grid.obj and deformed_vertices.obj (the whole "
            "structure by each method), path.svg and report.json, whose deformation object holds the "
            "grid/vertex agreement in voxels and the places where the structure folds over. No tubes, "
            "context or sculpting: `run` does the whole scene. NAME is the scene file's name without its "
            "extension unless --name is given. All files are written or none.");
        sub.add_option("SCENE", o->scene, "scene file (JSON, docs/scene.md)")->required()->type_name("FILE");
        sub.add_option("-o,--output", o->out, "output directory (created if missing)")
            ->required()
            ->type_name("DIR");
        sub.add_option("--name", o->name, "base name of the files")->type_name("NAME");
        return [o] {
          const Scene scene = load_scene(o->scene);
          run_scene(scene, o->out,
                    o->name.empty() ? std::filesystem::path(o->scene).stem().string() : o->name, true);
        };
      }};
}

}  // namespace serpentine::cli
