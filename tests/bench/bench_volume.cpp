// SPDX-License-Identifier: GPL-3.0-or-later
// The volume stage: mask → level set → mesh on the vessel sample at three resolutions, and on the
// liver CT of CGAL's data (label 255, 25.5 M voxels) when libcgal-demo is installed; reading the
// liver's .inr.gz alone for comparison.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>

#include "serpentine/volume/level_set.h"
#include "serpentine/volume/samples.h"
#include "serpentine/volume/volume_io.h"

namespace {

using namespace serpentine;

void mesh_labels(benchmark::State& state, const Volume& labels, int label) {
  MaskSpec spec;
  spec.labels = {label};
  std::size_t triangles = 0, active = 0;
  for (auto _ : state) {
    const Volume mask = make_mask(nullptr, &labels, spec, "bench");
    const LevelSet ls = level_set_from_mask(mask);
    const TriangleMesh mesh = mesh_level_set(ls);
    triangles = mesh.triangles.size();
    active = ls.active_voxels();
    benchmark::DoNotOptimize(mesh.positions.data());
  }
  state.counters["voxels"] = double(labels.geometry.voxel_count());
  state.counters["level_set_voxels"] = double(active);
  state.counters["triangles"] = double(triangles);
  state.counters["voxels_per_s"] = benchmark::Counter(double(labels.geometry.voxel_count()),
                                                      benchmark::Counter::kIsIterationInvariantRate);
}

void BM_VesselMask_LevelSet_Mesh(benchmark::State& state) {
  const SampleVolume vessel = make_sample("vessel", int(state.range(0)));
  mesh_labels(state, vessel.labels, 2);
}
BENCHMARK(BM_VesselMask_LevelSet_Mesh)->Arg(80)->Arg(160)->Arg(320)->Unit(benchmark::kMillisecond);

std::filesystem::path liver() {
  const auto path = std::filesystem::temp_directory_path() / "serpentine_bench_liver.inr.gz";
  if (!std::filesystem::exists(path) &&
      std::system(
          ("tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -O data/images/liver.inr.gz > " + path.string())
              .c_str()) != 0)
    return {};
  return path;
}

void BM_LiverRead(benchmark::State& state) {
  const auto path = liver();
  if (path.empty()) return state.SkipWithError("libcgal-demo's data.tar.gz is not installed");
  for (auto _ : state) {
    const Volume v = read_volume(path);
    benchmark::DoNotOptimize(v.values.data());
  }
}
BENCHMARK(BM_LiverRead)->Unit(benchmark::kMillisecond);

void BM_LiverLabel255_LevelSet_Mesh(benchmark::State& state) {
  const auto path = liver();
  if (path.empty()) return state.SkipWithError("libcgal-demo's data.tar.gz is not installed");
  const Volume v = read_volume(path);
  mesh_labels(state, v, 255);
}
BENCHMARK(BM_LiverLabel255_LevelSet_Mesh)->Unit(benchmark::kMillisecond)->Iterations(1);

}  // namespace

BENCHMARK_MAIN();
