// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine sculpt: the scene's sculpt strokes alone.
#include <algorithm>
#include <memory>
#include <optional>

#include "command.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/exporters/png.h"
#include "serpentine/pipeline/illustration.h"
#include "serpentine/pipeline/steps.h"
#include "serpentine/render/still.h"
#include "serpentine/volume/volume_io.h"

namespace serpentine::cli {
namespace {

struct SculptOptionsCli {
  std::string scene, out;
  int spp = 16;
};

// removed.EXT in the label volume's own format where we can write it; NRRD otherwise.
std::filesystem::path removed_path(const std::filesystem::path& dir, const std::filesystem::path& input) {
  if (const std::string ext = writable_volume_extension(input); !ext.empty()) return dir / ("removed" + ext);
  if (std::filesystem::is_directory(input)) return dir / "removed";  // DICOM in, DICOM series out
  return dir / "removed.nrrd";
}

void run_sculpt_command(const SculptOptionsCli& o) {
  const Scene scene = load_scene(o.scene);
  if (!scene.sculpt) throw InputError(o.scene, "sculpt", "a sculpt block expected (docs/scene.md)");
  const SculptResult r = [&] {
    const Activity shown("sculpt");
    return apply_sculpt(*scene.sculpt, scene.camera, scene.image);
  }();
  const std::size_t removed = std::size_t(std::count(r.removed.values.begin(), r.removed.values.end(), 1.0f));
  logger().info("{} strokes, {} tool points, {} voxels touched, {} removed", scene.sculpt->strokes.size(),
                r.points, r.grid.touched_voxels(), removed);
  const std::filesystem::path dir(o.out);
  OutputSet files;
  files.add(dir / "sculpt.vdb", r.grid.encode_vdb());
  for (auto& [path, bytes] : encode_volume(r.removed, removed_path(dir, scene.sculpt->volume)))
    files.add(path, std::move(bytes));
  // Stills of the context before and after, under the scene's camera.
  if (scene.context) {
    const Activity shown("stills before and after");
    const auto [before, after] = sculpt_before_after(scene, r);
    StillOptions so;
    so.spp = o.spp;
    files.add(dir / "before.png", encode_png(render_still(before, so)));
    files.add(dir / "after.png", encode_png(render_still(after, so)));
  }
  files.commit();
  for (const auto& p : files.paths()) logger().info("wrote {}", p.string());
}

}  // namespace

CommandSpec sculpt_command() {
  return {
      "sculpt", "the scene's sculpt strokes alone: sculpt.vdb, removed voxels, stills", [](CLI::App& sub) {
        auto o = std::make_shared<SculptOptionsCli>();
        sub.footer(
            "Applies the scene's sculpt strokes in order (thesis chapter 5). Each tool casts rays from its "
            "mask in the image (a circle, or a polygon), under the scene's camera, to the first voxel of "
            "material (a label not in sculpt.background, not yet removed), then spawns layers of points down "
            "to its depth: along the view (drill, and laser along a stroke) or along the surface normal "
            "(peel). Every point radiates a Gaussian footprint into a separate sculpting volume; voxels "
            "whose label the constraint protects are never written, voxel by voxel. The label volume is not "
            "modified. Writes DIR/sculpt.vdb (the sculpting volume on the label volume's grid; a scene's "
            "sculpt.grid reloads it), DIR/removed.EXT (0/1, in the label volume's format: .nii.gz in, "
            ".nii.gz out) and, when the scene has a context, DIR/before.png and DIR/after.png (opaque "
            "context, the structure, the scene's camera). Remove a stroke from the scene to undo it.");
        sub.add_option("SCENE", o->scene, "scene file with a sculpt block")->required()->type_name("FILE");
        sub.add_option("-o,--output", o->out, "output directory")
            ->check(non_empty_path())
            ->required()
            ->type_name("DIR");
        sub.add_option("--spp", o->spp, "samples per pixel of the stills")
            ->check(CLI::Range(1, 4096))
            ->capture_default_str()
            ->type_name("N");
        return [o] { run_sculpt_command(*o); };
      }};
}

}  // namespace serpentine::cli
