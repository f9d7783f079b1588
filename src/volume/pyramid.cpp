// SPDX-License-Identifier: GPL-3.0-or-later
// The resolution pyramid: volumes halved level by level (thesis section 4.1.2).
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>

#include "serpentine/volume/level_set.h"

namespace serpentine {

Volume halve(const Volume& volume, Reduce reduce) {
  const auto& d = volume.geometry.dims;
  Volume out;
  out.type = reduce == Reduce::majority ? volume.type : ScalarType::f32;
  out.geometry = volume.geometry;
  for (int a = 0; a < 3; ++a) out.geometry.dims[a] = (d[a] + 1) / 2;
  out.geometry.spacing = 2 * volume.geometry.spacing;
  out.geometry.origin = volume.geometry.index_to_world(Vec3(0.5, 0.5, 0.5));
  const auto& od = out.geometry.dims;
  out.values.resize(out.geometry.voxel_count());
  tbb::parallel_for(0, od[2], [&](int k) {
    float block[8];
    for (int j = 0; j < od[1]; ++j)
      for (int i = 0; i < od[0]; ++i) {
        int n = 0;
        for (int dz = 0; dz < 2; ++dz)
          for (int dy = 0; dy < 2; ++dy)
            for (int dx = 0; dx < 2; ++dx) {
              const int x = 2 * i + dx, y = 2 * j + dy, z = 2 * k + dz;
              if (x < d[0] && y < d[1] && z < d[2]) block[n++] = volume.at(x, y, z);
            }
        float value = 0;
        if (reduce == Reduce::mean) {
          double sum = 0;
          for (int m = 0; m < n; ++m) sum += block[m];
          value = static_cast<float>(sum / n);
        } else {
          // The most frequent value; ties go to the smallest.
          for (int m = 1; m < n; ++m)  // insertion sort of at most 8 values
            for (int q = m; q > 0 && block[q] < block[q - 1]; --q) std::swap(block[q], block[q - 1]);
          int best = 0;
          for (int m = 0, run = 1; m < n; ++m, ++run) {
            if (m > 0 && block[m] != block[m - 1]) run = 1;
            if (run > best) best = run, value = block[m];
          }
        }
        out.values[out.index(i, j, k)] = value;
      }
  });
  return out;
}

Vec3 pyramid_index(const Vec3& ijk, int from, int to) {
  Vec3 p = ijk;
  for (int level = from; level < to; ++level) p = (p.array() - 0.5) / 2.0;
  for (int level = from; level > to; --level) p = 2.0 * p.array() + 0.5;
  return p;
}

std::vector<Volume> make_pyramid(const Volume& volume, int levels, Reduce reduce) {
  std::vector<Volume> pyramid{volume};
  for (int level = 1; level < levels; ++level) pyramid.push_back(halve(pyramid.back(), reduce));
  return pyramid;
}

}  // namespace serpentine
