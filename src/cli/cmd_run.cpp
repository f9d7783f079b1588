// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine run and serpentine demo: the whole pipeline of a scene; serpentine deform: its
// structure sections alone.
#include <memory>

#include "command.h"
#include "demo_scene.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/pipeline/illustration.h"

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
  int spp = 0, width = 0;  ///< the still's, over the scene's output block (0: the scene's)
  bool no_still = false;
};

// --spp, --width and --no-still: a quick preview, or no still at all.
void still_options(CLI::App& sub, RunOptions& o) {
  sub.add_option("--spp", o.spp, "the still's samples per pixel (default: output.still.spp)")
      ->check(CLI::Range(1, 4096));
  sub.add_option("--width", o.width, "the still's width in pixels, the height keeping the aspect")
      ->check(CLI::Range(16, 16384));
  sub.add_flag("--no-still", o.no_still, "write no still");
}

Scene with_still_options(Scene scene, const RunOptions& o) {
  if (o.spp > 0) scene.output.spp = o.spp;
  if (o.width > 0) scene.output.width = o.width;
  if (o.no_still) scene.output.still = false;
  return scene;
}

// SCENE, -o DIR and --name, shared by run and deform.
std::shared_ptr<RunOptions> scene_options(CLI::App& sub) {
  auto o = std::make_shared<RunOptions>();
  sub.add_option("SCENE", o->scene, "scene file (JSON, docs/scene.md)")->required()->type_name("FILE");
  sub.add_option("-o,--output", o->out, "output directory (created if missing)")
      ->check(non_empty_path())
      ->required()
      ->type_name("DIR");
  sub.add_option("--name", o->name, "base name of the files")->check(plain_file_name())->type_name("NAME");
  still_options(sub, *o);
  return o;
}

std::string base_name(const RunOptions& o) {
  return o.name.empty() ? std::filesystem::path(o.scene).stem().string() : o.name;
}

// Builds the illustration of `scene` and writes its files, all or none.
void run_scene(const Scene& scene, const std::filesystem::path& dir, const std::string& base,
               bool deform_only = false) {
  Progress progress("path", path_progress_steps(scene.curve.rows * scene.curve.cols));
  BuildOptions options;
  options.deform_only = deform_only;
  const Illustration ill = build_illustration(scene, options, &progress);
  OutputSet files;
  try {
    files = illustration_files(ill, dir, base);
  } catch (const InputError& e) {  // the still's size: the scene's, or --width's
    if (!e.source().empty()) throw;
    throw e.with_source(scene.source);
  }
  files.commit();
  for (const auto& p : files.paths()) logger().info("wrote {}", p.string());
}

}  // namespace

CommandSpec run_command() {
  return {
      "run", "the whole pipeline of a scene: glTF, OBJ, PNG still, report", [](CLI::App& sub) {
        sub.footer(
            std::string(
                "Builds the snaking curve of SCENE and fills each section: a tube (nested layers "
                "stripped one per section), the structure deformed along it (docs/deformation.md; the "
                "report's deformation object and deformed_grid.obj, deformed_vertices.obj), or the "
                "cross-section image swept along it; each section ends in a focal cap. Then the still. ") +
            kRunFiles + " NAME is the scene file's name without its extension unless --name is given.");
        auto o = scene_options(sub);
        return [o] { run_scene(with_still_options(load_scene(o->scene), *o), o->out, base_name(*o)); };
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
            ->check(non_empty_path())
            ->required()
            ->type_name("DIR");
        still_options(sub, *o);
        return [o] {
          run_scene(with_still_options(parse_scene(kDemoScene, "built-in demo scene"), *o), o->out, "demo");
        };
      }};
}

CommandSpec deform_command() {
  return {
      "deform", "lay a scene's structure along its snaking curve: grid and vertex deformation",
      [](CLI::App& sub) {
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
        auto o = scene_options(sub);
        return [o] { run_scene(with_still_options(load_scene(o->scene), *o), o->out, base_name(*o), true); };
      }};
}

}  // namespace serpentine::cli
