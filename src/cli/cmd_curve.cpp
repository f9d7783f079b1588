// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine curve: the snaking curve of a scene and its three files.
#include <memory>

#include "command.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/log.h"
#include "serpentine/core/progress.h"
#include "serpentine/curve/metrics.h"
#include "serpentine/exporters/curve_files.h"
#include "serpentine/model/scene.h"
#include "serpentine/pipeline/illustration.h"

namespace serpentine::cli {
namespace {

struct CurveOptionsCli {
  std::string scene, out;
};

void run_curve(const CurveOptionsCli& o) {
  const Scene scene = load_scene(o.scene);
  Progress progress("path", path_progress_steps(scene.curve.rows * scene.curve.cols));
  const SnakingCurve curve = make_scene_curve(scene, &progress);
  const CurveMetrics m = measure_curve(curve, scene.camera, scene.image);
  logger().info("{}x{} grid: path of {} nodes, total turn {:.1f} deg ({}), {} switchbacks across {}",
                curve.grid.rows, curve.grid.cols, curve.path.nodes.size(),
                rad_to_deg(curve.path.total_turn_rad), optimality_text(curve.path), m.switchbacks,
                m.sweep_axis);
  logger().info("curve length {:.1f}, {:.0f}% oriented toward the viewer, {}/{} caps facing the eye",
                m.length, 100 * m.toward_viewer, m.caps_facing_camera, curve.sections.size());
  warn_caps(scene.source, curve, m);
  const std::filesystem::path dir(o.out);
  OutputSet out;
  out.add(dir / "curve.json", curve_json(curve, m, scene.camera, scene.image));
  out.add(dir / "curve.obj", curve_obj(curve));
  out.add(dir / "path.svg", path_svg(curve, m, scene.camera, scene.image));
  out.commit();
  for (const auto& p : out.paths()) logger().info("wrote {}", p.string());
}

}  // namespace

CommandSpec curve_command() {
  return {
      "curve", "the snaking curve of a scene: curve.json, curve.obj, path.svg", [](CLI::App& sub) {
        auto o = std::make_shared<CurveOptionsCli>();
        sub.footer(
            "Reads a scene file (docs/scene.md), finds the minimum-turn path on its grid, moves nodes, lifts "
            "them to 3D by reverse projection onto view-aligned planes (uniform or logarithmic depth "
            "spacing), "
            "and fits the cubic clamped NURBS snaking curve with its weights and forced tangents (thesis "
            "chapter 3). Writes DIR/curve.json (path, NURBS in world coordinates, sections, metrics), "
            "DIR/curve.obj (the evaluated curve and its control polygon as OBJ lines) and DIR/path.svg (box, "
            "grid, nodes, path, projected curve and focal caps). All three are written or none.");
        sub.add_option("SCENE", o->scene, "scene file (JSON)")->required()->type_name("FILE");
        sub.add_option("-o,--output", o->out, "output directory (created if missing)")
            ->check(non_empty_path())
            ->required()
            ->type_name("DIR");
        return [o] { run_curve(*o); };
      }};
}

}  // namespace serpentine::cli
