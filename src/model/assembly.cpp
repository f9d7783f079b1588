// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/model/assembly.h"

#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/curve/arc_length.h"

namespace serpentine {
namespace {

/// The colour of plain tube section k: path.svg's colour for it, as a linear colour.
Material default_material(std::size_t k) {
  Material m;
  m.name = "section_" + std::to_string(k + 1);
  m.base_color = *parse_hex_color(section_palette()[k % section_palette().size()]);
  return m;
}

}  // namespace

std::vector<TubeSection> tube_sections(const Scene& scene, const SnakingCurve& curve) {
  const double length = ArcLength(curve.nurbs).total();
  std::vector<TubeSection> out;
  for (std::size_t k = 0; k < scene.sections.size(); ++k) {
    const SectionParams& sp = scene.sections[k];
    if (sp.source != SectionSource::tube) continue;  // the deformed structure fills it
    TubeSection t;
    t.index = int(k);
    t.s0 = curve.sections[k].start * length;
    t.s1 = curve.sections[k].end * length;
    t.cap_scale = sp.cap.scale;
    t.cap_tilt_deg = sp.cap.tilt_deg;
    if (scene.layers.empty()) {
      Material m = default_material(k);
      if (sp.color) m.base_color = *sp.color;
      t.names = {"tube"};
      t.radii = {sp.radius};
      t.materials = {m};
    } else {
      const std::size_t first = std::size_t(sp.strip.value_or(int(std::min(k, scene.layers.size() - 1))));
      for (std::size_t i = first; i < scene.layers.size(); ++i) {
        t.names.push_back(scene.layers[i].name);
        t.radii.push_back(scene.layers[i].radius);
        t.materials.push_back(scene.layers[i].material);
      }
    }
    out.push_back(std::move(t));
  }
  return out;
}

TubeAssembly make_tube_assembly(const Scene& scene, const SnakingCurve& curve) {
  TubeAssembly out;
  out.sections = tube_sections(scene, curve);
  out.clearance = check_clearance(curve.nurbs, out.sections);
  if (!out.clearance.clear()) {
    if (scene.tube.on_overlap == OverlapPolicy::fail)
      throw InputError(
          scene.source, "sections",
          out.clearance.describe() +
              "; make the tube thinner, the depth change larger, or set tube.on_overlap to \"shrink\"");
    if (scene.tube.on_overlap == OverlapPolicy::warn)
      logger().warn("tubes overlap: {}", out.clearance.describe());
    // Shrink: the factor is re-checked, since thinner tubes make more pairs count as far apart.
    for (int round = 0; round < 8 && scene.tube.on_overlap == OverlapPolicy::shrink && !out.clearance.clear();
         ++round) {
      out.shrink_factor *= out.clearance.shrink_factor;
      out.sections = scaled(tube_sections(scene, curve), out.shrink_factor);
      out.clearance = check_clearance(curve.nurbs, out.sections);
    }
    if (scene.tube.on_overlap == OverlapPolicy::shrink)
      logger().info("tube radii scaled by {:.3f} to clear the curve: {}", out.shrink_factor,
                    out.clearance.describe());
  }
  TubeOptions options;
  options.segments = scene.tube.segments;
  out.assembly.parts = build_tube(curve.nurbs, scene.camera.position, out.sections, options);
  // The curve itself, as a line, for modellers to re-sweep or rig along.
  const ArcLength arc(curve.nurbs);
  Line line;
  line.name = "snaking_curve";
  line.material.name = "curve";
  line.material.base_color = {0.05, 0.05, 0.05, 1};
  for (double u : arc.uniform_params(512)) line.points.push_back(curve.nurbs.point(u));
  out.assembly.lines.push_back(std::move(line));
  out.assembly.camera = scene.camera;
  out.assembly.image = scene.image;
  return out;
}

}  // namespace serpentine
