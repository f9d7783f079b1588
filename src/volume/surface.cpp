// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/volume/surface.h"

#include <fmt/format.h>

#include <cmath>
#include <utility>

#include "serpentine/core/error.h"
#include "serpentine/core/log.h"
#include "serpentine/volume/mask_mesh.h"
#include "serpentine/volume/volume_io.h"

namespace serpentine {

std::vector<int> resolve_labels(const std::vector<std::string>& names, const LabelTable& table,
                                const std::string& source, const std::string& field) {
  std::vector<int> ids;
  for (std::size_t n = 0; n < names.size(); ++n) {
    const std::string& name = names[n];
    std::size_t used = 0;
    int id = -1;
    try {
      id = std::stoi(name, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == name.size() && id >= 0) {
      ids.push_back(id);
      continue;
    }
    bool found = false;
    for (const auto& [label, info] : table)
      if (info.name == name) ids.push_back(label), found = true;
    if (!found) {
      std::vector<std::string> known;
      for (const auto& entry : table) known.push_back(entry.second.name);
      throw InputError(
          source, fmt::format("{}[{}]", field, n),
          table.empty()
              ? fmt::format("a label id expected, got '{}' (no label table given)", name)
              : fmt::format("a label id or one of {} expected, got '{}'", fmt::join(known, ", "), name));
    }
  }
  return ids;
}

Surface extract_surface(const SurfaceSpec& spec, const std::string& source, const std::string& prefix) {
  const std::string name =
      prefix.empty() || prefix == "--" ? "structure" : prefix.substr(0, prefix.size() - 1);
  const int modes = int(!spec.labels.empty()) + int(spec.range.has_value()) + int(spec.iso.has_value());
  if (modes != 1)
    throw InputError(source, prefix + "labels",
                     "exactly one of labels, an intensity range or an iso-value expected");
  if (spec.level < 0 || spec.level > 6)
    throw InputError(source, prefix + "level", "a pyramid level 0 to 6 expected");
  if (!(spec.adaptivity >= 0 && spec.adaptivity <= 1))
    throw InputError(source, prefix + "adaptivity", "a number from 0 to 1 expected");

  Volume first = read_volume(spec.volume);
  std::optional<Volume> label_volume;
  if (spec.label_file) label_volume = read_volume(*spec.label_file);

  // Labels come from the label file when there is one, else from the volume itself.
  const bool by_labels = !spec.labels.empty();
  const Volume* labels = label_volume ? &*label_volume : (by_labels ? &first : nullptr);
  const Volume* intensity = label_volume || !by_labels ? &first : nullptr;
  if (by_labels && !label_volume && !integer_valued(first))
    throw InputError(spec.volume.string(), "data",
                     "integer label values expected to select labels (give the labels with a label file)");

  MaskSpec mask_spec;
  Surface out;
  if (spec.label_table) out.table = read_label_table(*spec.label_table);
  const LabelTable& table = out.table;
  if (by_labels)
    out.label_ids = mask_spec.labels = resolve_labels(spec.labels, table, source, prefix + "labels");
  mask_spec.range = spec.range;
  mask_spec.iso = spec.iso;
  mask_spec.box = spec.box;
  // An iso-surface of intensities without a box keeps sub-voxel accuracy by meshing the intensities
  // themselves; masks (labels, ranges, boxes) mesh the 0.5 level of the mask.
  const bool smooth_iso = spec.iso && !spec.box && !spec.removed;
  // One volume, not needed once its mask is made: the mask is made in its place.
  Volume mask = !label_volume && !smooth_iso ? make_mask(std::move(first), mask_spec, source)
                                             : make_mask(intensity, labels, mask_spec, source);
  if (spec.removed) {  // sculpted away: the voxels count as outside
    if (!spec.removed->geometry.same_grid(mask.geometry))
      throw InputError(source, prefix + "volume",
                       "the sculpted label volume's grid must match this volume's");
    for (std::size_t n = 0; n < mask.values.size(); ++n)
      if (spec.removed->values[n] != 0) mask.values[n] = 0;
  }
  out.grid = mask.geometry;
  for (float v : mask.values) out.mask_voxels += v != 0;
  if (spec.keep_mask) out.mask = mask;

  Volume field_volume = smooth_iso ? *intensity : std::move(mask);  // the mask is not used below
  // On integer data "value >= iso" is "value > iso - 0.5": meshing there agrees with the mask and
  // keeps a surface when iso is the largest value (a 0/1 volume at iso 1).
  const double iso = smooth_iso ? (integer_valued(*intensity) ? std::ceil(*spec.iso) - 0.5 : *spec.iso) : 0.5;
  for (int level = 0; level < spec.level; ++level) field_volume = halve(field_volume, Reduce::mean);
  const bool direct = !spec.level_set_wanted && !smooth_iso && !spec.removed && spec.adaptivity <= 0 &&
                      spec.level_set.voxel_size <= 0 && spec.level_set.smoothing <= kMaskMeshMaxSmoothing;
  logger().debug("{}: {} mask voxels, level {} grid {}x{}x{}{}", name, out.mask_voxels, spec.level,
                 field_volume.geometry.dims[0], field_volume.geometry.dims[1], field_volume.geometry.dims[2],
                 direct ? ", meshed from the voxels" : "");
  if (direct) {  // the mesh alone, straight from the voxels (mask_mesh.h)
    MaskMeshOptions options;
    options.smoothing = spec.level_set.smoothing;
    out.mesh = mesh_mask(field_volume, 0.5, options);
  } else {
    // The mask's bounds at this level: a halved mask is a fraction in [0, 1], and any non-zero part
    // counts, which is what mask_bounds tests.
    std::optional<std::pair<std::array<int, 3>, std::array<int, 3>>> region;
    if (!smooth_iso) region = mask_bounds(field_volume);
    try {
      out.level_set = level_set_from_volume(field_volume, iso, spec.level_set, region);
    } catch (const InputError& e) {  // the memory check names no file; this is the one
      throw e.with_source(spec.volume.string());
    }
    if (spec.removed) smooth_level_set_near(out.level_set, *spec.removed, spec.removed_smoothing);
    out.level_set.set_name(name);
    out.mesh = mesh_level_set(out.level_set, spec.adaptivity);
  }
  if (out.mesh.triangles.empty())
    throw InputError(source, prefix + "level",
                     "the surface is empty at this resolution (try a lower level or more voxels)");
  return out;
}

}  // namespace serpentine
