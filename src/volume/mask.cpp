// SPDX-License-Identifier: GPL-3.0-or-later
// Masks of a volume: labels, an intensity range or an iso-value, inside a box; their bounds.
#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "serpentine/core/error.h"
#include "serpentine/volume/level_set.h"

namespace serpentine {
namespace {

using Region = std::pair<std::array<int, 3>, std::array<int, 3>>;

}  // namespace

namespace {

// Writes 1 where `tested`'s voxel is selected by `spec`, else 0, into `out` (which may be
// `tested`'s own values: each voxel is read before it is written, and by no other).
void select_voxels(const Volume& tested, const MaskSpec& spec, float* out) {
  const auto& g = tested.geometry;
  const Eigen::Matrix3d a = g.index_to_world_matrix();
  const std::vector<int>& ids = spec.labels;
  const bool by_labels = !ids.empty();
  tbb::parallel_for(0, g.dims[2], [&](int k) {
    for (int j = 0; j < g.dims[1]; ++j)
      for (int i = 0; i < g.dims[0]; ++i) {
        const std::size_t n = tested.index(i, j, k);
        const float v = tested.values[n];
        bool in;
        if (by_labels)
          in = std::find(ids.begin(), ids.end(), static_cast<int>(v)) != ids.end() && v == std::floor(v);
        else if (spec.range)
          in = v >= spec.range->first && v <= spec.range->second;
        else
          in = spec.iso && v >= *spec.iso;
        if (in && spec.box) {
          const Vec3 p = spec.box->voxels ? Vec3(i, j, k) : Vec3(g.origin + a * Vec3(i, j, k));
          in = !(p.array() < spec.box->min.array()).any() && !(p.array() > spec.box->max.array()).any();
        }
        out[n] = in ? 1.0f : 0.0f;
      }
  });
}

void check_not_empty(const Volume& mask, const MaskSpec& spec, const std::string& source_name) {
  if (mask_bounds(mask)) return;
  const std::string what = !spec.labels.empty() ? fmt::format("labels {}", fmt::join(spec.labels, ","))
                           : spec.range         ? "the intensity range"
                                                : "the iso-value";
  throw InputError(
      source_name, "mask",
      "no voxel selected by " + what + (spec.box ? " inside the box" : "") + "; nothing to mesh");
}

}  // namespace

Volume make_mask(const Volume* intensity, const Volume* labels, const MaskSpec& spec,
                 const std::string& source_name) {
  const bool by_labels = !spec.labels.empty();
  const Volume* tested = by_labels ? labels : intensity;
  if (!tested)
    throw InputError(
        source_name, by_labels ? "labels" : "iso",
        by_labels ? "a label volume expected to select labels from" : "an intensity volume expected");
  if (intensity && labels && !intensity->geometry.same_grid(labels->geometry))
    throw InputError(
        source_name, "label_file",
        "the label volume's grid (dims, spacing, origin, direction) must match the intensity volume's");
  Volume mask;
  mask.geometry = tested->geometry;
  mask.type = ScalarType::u8;
  mask.values.resize(tested->values.size());
  select_voxels(*tested, spec, mask.values.data());
  check_not_empty(mask, spec, source_name);
  return mask;
}

Volume make_mask(Volume&& tested, const MaskSpec& spec, const std::string& source_name) {
  Volume mask = std::move(tested);
  select_voxels(mask, spec, mask.values.data());
  mask.type = ScalarType::u8;
  check_not_empty(mask, spec, source_name);
  return mask;
}

std::optional<Region> mask_bounds(const Volume& mask) {
  const auto& d = mask.geometry.dims;
  Region r{{d[0], d[1], d[2]}, {-1, -1, -1}};
  for (int k = 0; k < d[2]; ++k)
    for (int j = 0; j < d[1]; ++j)
      for (int i = 0; i < d[0]; ++i)
        if (mask.values[mask.index(i, j, k)] != 0) {
          const int ijk[3] = {i, j, k};
          for (int a = 0; a < 3; ++a) {
            r.first[a] = std::min(r.first[a], ijk[a]);
            r.second[a] = std::max(r.second[a], ijk[a]);
          }
        }
  if (r.second[0] < 0) return std::nullopt;
  return r;
}

}  // namespace serpentine
