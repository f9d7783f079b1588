// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine run and serpentine demo: the whole pipeline of a scene.
#include <memory>

#include "command.h"
#include "pipeline.h"

namespace serpentine::cli {
namespace {

constexpr const char* kRunFiles =
    "Writes DIR/NAME.gltf + NAME.bin, NAME.glb, NAME.obj + NAME.mtl (metres), NAME.png (the Embree still, "
    "rendered "
    "from the glTF model as written, with the scene's camera), path.svg and report.json (curve metrics, tube "
    "clearance, part counts, timings), as the scene's output block asks. A scene with structure and context "
    "blocks also meshes them from their volume (docs/volumes.md), adds them to the model and writes their "
    "level sets to NAME.vdb. All files are written or none.";

struct RunOptions {
  std::string scene, out, name;
};

}  // namespace

CommandSpec run_command() {
  return {
      "run", "the whole pipeline of a scene: glTF, OBJ, PNG still, report", [](CLI::App& sub) {
        auto o = std::make_shared<RunOptions>();
        sub.footer(std::string(
                       "Builds the snaking curve of SCENE, the tube of every section (nested layers stripped "
                       "one per section, focal caps flared and tilted toward the viewer) and the still. ") +
                   kRunFiles +
                   " NAME is the scene file's name without its extension unless --name is given.");
        sub.add_option("SCENE", o->scene, "scene file (JSON, docs/scene.md)")->required()->type_name("FILE");
        sub.add_option("-o,--output", o->out, "output directory (created if missing)")
            ->required()
            ->type_name("DIR");
        sub.add_option("--name", o->name, "base name of the files")->type_name("NAME");
        return [o] {
          const Scene scene = load_scene(o->scene);
          run_scene(scene, o->out,
                    o->name.empty() ? std::filesystem::path(o->scene).stem().string() : o->name);
        };
      }};
}

CommandSpec demo_command() {
  return {
      "demo", "run on the built-in coaxial-cable scene", [](CLI::App& sub) {
        auto o = std::make_shared<RunOptions>();
        sub.footer(
            std::string("Runs the built-in scene (samples/demo_coax.json): a coaxial cable of four layers "
                        "(jacket, shield, dielectric, copper) along a 3x4 snaking curve with four sections, "
                        "each section stripping the outermost layer, after thesis Figure 6.13. ") +
            kRunFiles + " NAME is demo.");
        sub.add_option("-o,--output", o->out, "output directory (created if missing)")
            ->required()
            ->type_name("DIR");
        return [o] { run_scene(parse_scene(demo_scene_text(), "built-in demo scene"), o->out, "demo"); };
      }};
}

}  // namespace serpentine::cli
