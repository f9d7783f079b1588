// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/volume/volume.h"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <limits>

#include "serpentine/core/error.h"

namespace serpentine {

const char* scalar_type_name(ScalarType type) {
  switch (type) {
    case ScalarType::u8:
      return "uint8";
    case ScalarType::i8:
      return "int8";
    case ScalarType::u16:
      return "uint16";
    case ScalarType::i16:
      return "int16";
    case ScalarType::u32:
      return "uint32";
    case ScalarType::i32:
      return "int32";
    case ScalarType::f32:
      return "float32";
    case ScalarType::f64:
      return "float64";
  }
  return "unknown";
}

Vec3 VolumeGeometry::world_to_index(const Vec3& world) const {
  return index_to_world_matrix().inverse() * (world - origin);
}

bool VolumeGeometry::same_grid(const VolumeGeometry& other, double tolerance) const {
  return dims == other.dims && (spacing - other.spacing).cwiseAbs().maxCoeff() <= tolerance &&
         (origin - other.origin).cwiseAbs().maxCoeff() <= tolerance &&
         (direction - other.direction).cwiseAbs().maxCoeff() <= tolerance;
}

std::pair<Vec3, Vec3> VolumeGeometry::world_bounds() const {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 ijk((corner & 1) ? dims[0] - 1 : 0, (corner & 2) ? dims[1] - 1 : 0,
                   (corner & 4) ? dims[2] - 1 : 0);
    const Vec3 w = index_to_world(ijk);
    lo = lo.cwiseMin(w);
    hi = hi.cwiseMax(w);
  }
  return {lo, hi};
}

std::pair<double, double> Volume::range() const {
  if (values.empty()) return {0, 0};
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  return {*lo, *hi};
}

double Volume::sample(const Vec3& ijk, double outside) const {
  const auto& d = geometry.dims;
  const double fx = std::floor(ijk.x()), fy = std::floor(ijk.y()), fz = std::floor(ijk.z());
  if (!(fx >= -1 && fy >= -1 && fz >= -1 && fx < d[0] && fy < d[1] && fz < d[2])) return outside;
  const int x = static_cast<int>(fx), y = static_cast<int>(fy), z = static_cast<int>(fz);
  const double tx = ijk.x() - fx, ty = ijk.y() - fy, tz = ijk.z() - fz;
  auto value = [&](int i, int j, int k) -> double {
    if (i < 0 || j < 0 || k < 0 || i >= d[0] || j >= d[1] || k >= d[2]) return outside;
    return values[index(i, j, k)];
  };
  const double c00 = value(x, y, z) * (1 - tx) + value(x + 1, y, z) * tx;
  const double c10 = value(x, y + 1, z) * (1 - tx) + value(x + 1, y + 1, z) * tx;
  const double c01 = value(x, y, z + 1) * (1 - tx) + value(x + 1, y, z + 1) * tx;
  const double c11 = value(x, y + 1, z + 1) * (1 - tx) + value(x + 1, y + 1, z + 1) * tx;
  return (c00 * (1 - ty) + c10 * ty) * (1 - tz) + (c01 * (1 - ty) + c11 * ty) * tz;
}

std::map<int, std::size_t> label_histogram(const Volume& labels) {
  std::map<int, std::size_t> counts;
  // Runs of equal labels are the common case; count them without a map lookup per voxel.
  std::size_t run = 0;
  float current = labels.values.empty() ? 0.0f : labels.values.front();
  for (float v : labels.values) {
    if (v != current) {
      counts[static_cast<int>(current)] += run;
      current = v;
      run = 0;
    }
    ++run;
  }
  if (run > 0) counts[static_cast<int>(current)] += run;
  return counts;
}

bool integer_valued(const Volume& volume) {
  return std::all_of(volume.values.begin(), volume.values.end(),
                     [](float v) { return v == std::nearbyint(v) && std::abs(v) < 16777216.0f; });
}

}  // namespace serpentine
