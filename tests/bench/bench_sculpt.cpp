// SPDX-License-Identifier: GPL-3.0-or-later
// Constrained point radiation: footprints per second at three kernel radii, and one drill stroke
// (a 40-pixel circle, 60 voxels deep) into a 256^3 label volume of nested shells with a protected core.
#include <benchmark/benchmark.h>

#include <algorithm>

#include "serpentine/sculpt/sculpt.h"

namespace {

using namespace serpentine;

Volume shells(int n) {
  Volume v;
  v.geometry.dims = {n, n, n};
  v.values.resize(v.geometry.voxel_count());
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int d = std::min({i, j, k, n - 1 - i, n - 1 - j, n - 1 - k});
        v.values[v.index(i, j, k)] = float(d < n / 16 ? 0 : d < n / 4 ? 1 : d < n / 3 ? 2 : 3);
      }
  return v;
}

const Volume& volume256() {
  static const Volume v = shells(256);
  return v;
}

void BM_Footprints(benchmark::State& state) {
  const Volume& labels = volume256();
  RadiationParams p;
  p.radius = double(state.range(0));
  SculptConstraint c;
  c.forbidden = {3};
  std::size_t n = 0;
  for (auto _ : state) {
    SculptGrid sculpt(labels.geometry, p, c, &labels);
    for (int f = 0; f < 1000; ++f) sculpt.radiate(Vec3(40 + (f % 50) * 3.0, 60 + (f / 50) * 5.0, 100));
    n += sculpt.footprints();
    benchmark::DoNotOptimize(&sculpt);
  }
  state.counters["footprints_per_s"] = benchmark::Counter(double(n), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Footprints)->Arg(2)->Arg(4)->Arg(8)->Unit(benchmark::kMillisecond);

void BM_DrillStroke256(benchmark::State& state) {
  const Volume& labels = volume256();
  RadiationParams p;
  p.radius = 3;
  SculptConstraint c;
  c.forbidden = {3};
  Camera cam;
  cam.position = Vec3(127.5, 127.5, 900);
  cam.look_at = Vec3(127.5, 127.5, 0);
  cam.fov_deg = 30;
  ToolStroke stroke;
  stroke.centre_px = Vec2(640, 480);
  stroke.radius_px = 40;
  stroke.depth = 60;
  std::size_t points = 0, removed = 0;
  for (auto _ : state) {
    SculptGrid sculpt(labels.geometry, p, c, &labels);
    const auto pts = tool_points(labels, sculpt, cam, ImageSize{1280, 960}, stroke);
    sculpt.radiate(pts);
    points = pts.size();
    removed = sculpt.touched_voxels();
    benchmark::DoNotOptimize(&sculpt);
  }
  state.counters["tool_points"] = double(points);
  state.counters["touched_voxels"] = double(removed);
}
BENCHMARK(BM_DrillStroke256)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
