// SPDX-License-Identifier: GPL-3.0-or-later
// The deform stage: the grid deformation of a capsule of ~1M output voxels (output voxels sampled
// per second, and with the narrow-band rebuild), the vertex deformation of a 1M-vertex tube
// (vertices per second), a mesh structure of 1k to 1M triangles laid along the stem sample's curve
// by the pipeline library with and without the grid comparison (split, fit, fold checks included),
// and the whole pipeline on the bent-vessel sample (the program, run as a user runs it, still
// included).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include <fstream>
#include <nlohmann/json.hpp>

#include "serpentine/curve/nurbs.h"
#include "serpentine/deform/deform.h"
#include "serpentine/model/scene.h"
#include "serpentine/pipeline/illustration.h"

namespace {

using namespace serpentine;

// The capsule of radius 12 voxels along x from 16 to 516, and its straight skeleton.
struct Capsule {
  LevelSet level_set;
  TriangleMesh mesh;
  NurbsCurve skeleton = clamped_bspline({{16, 16, 16}, {183, 16, 16}, {349, 16, 16}, {516, 16, 16}});
};

const Capsule& capsule() {
  static const Capsule c = [] {
    Capsule out;
    Volume v;
    v.geometry.dims = {532, 32, 32};
    v.type = ScalarType::u8;
    v.values.assign(v.geometry.voxel_count(), 0.0f);
    for (int k = 0; k < 32; ++k)
      for (int j = 0; j < 32; ++j)
        for (int i = 0; i < 532; ++i) {
          const double x = std::clamp(double(i), 16.0, 516.0);
          v.values[v.index(i, j, k)] = std::hypot(i - x, std::hypot(j - 16.0, k - 16.0)) <= 12 ? 1.0f : 0.0f;
        }
    out.level_set = level_set_from_mask(v);
    out.mesh = mesh_level_set(out.level_set);
    return out;
  }();
  return c;
}

// A snaking target 1.5 times as long as the skeleton.
SweepMap make_map(const NurbsCurve& skeleton) {
  const NurbsCurve target = clamped_bspline(
      {{0, 0, 0}, {250, 0, 0}, {300, 150, 40}, {50, 200, 80}, {50, 350, 120}, {300, 400, 160}});
  const SweepCurve src(skeleton, 0.5, Vec3(0, 0, 1), 8);
  const SweepCurve tgt(target, 0.5, src.frames().front().normal, 8);
  SweepOptions o;
  o.target_s1 = 1.5 * src.length();
  return SweepMap(src, tgt, o);
}

void BM_GridDeformCapsule(benchmark::State& state) {
  const Capsule& c = capsule();
  const SweepMap map = make_map(c.skeleton);
  const GridDeformOptions o = grid_options_for(map, radial_profile(map, c.mesh.positions, 1.0), 1.0);
  double sampled = 0, sample_s = 0, voxels_out = 0;
  for (auto _ : state) {
    GridDeformStats stats;
    const LevelSet out = deform_level_set(c.level_set, map, o, &stats);
    sampled += double(stats.voxels);
    sample_s += stats.sample_seconds;
    voxels_out = double(out.active_voxels());
    benchmark::DoNotOptimize(&out);
  }
  state.counters["voxels_sampled"] = sampled / double(state.iterations());
  state.counters["sampled_voxels_per_s"] = sampled / sample_s;
  state.counters["voxels_per_s"] = benchmark::Counter(sampled, benchmark::Counter::kIsRate);
  state.counters["band_voxels_out"] = voxels_out;
}
BENCHMARK(BM_GridDeformCapsule)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// The million-vertex tube of BM_VertexDeformMillion and the benchmarks of its parts: radius 12
// around the capsule's skeleton, 1000 × 1000 vertices.
constexpr int kTubeAround = 1000, kTubeAlong = 1000;
std::vector<Vec3> tube_positions() {
  const int around = kTubeAround, along = kTubeAlong;
  std::vector<Vec3> p;
  for (int j = 0; j < along; ++j)
    for (int i = 0; i < around; ++i) {
      const double t = 2 * kPi * i / around;
      p.emplace_back(16 + 500.0 * j / (along - 1), 16 + 12 * std::cos(t), 16 + 12 * std::sin(t));
    }
  return p;
}

TriangleMesh tube_mesh() {
  TriangleMesh m;
  m.positions = tube_positions();
  const int around = kTubeAround, along = kTubeAlong;
  for (int j = 0; j + 1 < along; ++j)
    for (int i = 0; i < around; ++i) {
      const int a = j * around + i, b = j * around + (i + 1) % around;
      m.triangles.push_back({a, b, b + around});
      m.triangles.push_back({a, b + around, a + around});
    }
  return m;
}

// In the mesh's own storage, as Blender's Curve modifier deforms its evaluated copy (whose making
// bench_blender_curve.py subtracts): the copy is made outside the timing. The normals included.
void BM_VertexDeformMillion(benchmark::State& state) {
  const TriangleMesh m = tube_mesh();
  const SweepMap map = make_map(capsule().skeleton);
  for (auto _ : state) {
    state.PauseTiming();
    TriangleMesh copy = m;
    state.ResumeTiming();
    TriangleMesh out = deform_vertices(std::move(copy), map);
    benchmark::DoNotOptimize(out.positions.data());
    state.PauseTiming();  // its memory given back untimed
    out = TriangleMesh();
    state.ResumeTiming();
  }
  state.counters["vertices"] = double(m.positions.size());
  state.counters["vertices_per_s"] = benchmark::Counter(
      double(m.positions.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VertexDeformMillion)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// Into a new mesh (the input kept): its positions, normals and triangles are fresh memory.
void BM_VertexDeformMillionCopy(benchmark::State& state) {
  const TriangleMesh m = tube_mesh();
  const SweepMap map = make_map(capsule().skeleton);
  for (auto _ : state) {
    const TriangleMesh out = deform_vertices(m, map);
    benchmark::DoNotOptimize(out.positions.data());
  }
  state.counters["vertices_per_s"] = benchmark::Counter(
      double(m.positions.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_VertexDeformMillionCopy)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

// The tube's positions welded (the seam-aware normals' grouping), and carried by the sweep map
// alone (serially: the nearest-point search and the frames), the two largest parts of
// BM_VertexDeformMillion.
void BM_WeldMillion(benchmark::State& state) {
  TriangleMesh m;
  m.positions = tube_positions();
  for (auto _ : state) benchmark::DoNotOptimize(weld_by_position(m).data());
  state.counters["positions_per_s"] = benchmark::Counter(
      double(m.positions.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_WeldMillion)->Unit(benchmark::kMillisecond)->Iterations(10)->UseRealTime();

void BM_SweepForwardMillion(benchmark::State& state) {
  const std::vector<Vec3> p = tube_positions();
  const SweepMap map = make_map(capsule().skeleton);
  for (auto _ : state) {
    Vec3 sum = Vec3::Zero();
    for (const Vec3& q : p) sum += map.forward(q);
    benchmark::DoNotOptimize(sum);
  }
  state.counters["points_per_s"] =
      benchmark::Counter(double(p.size()) * double(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SweepForwardMillion)->Unit(benchmark::kMillisecond)->Iterations(3);

// A closed tube of about `triangles` triangles (radius 3, from z = 0 to z = 60, flat caps) as an
// OBJ, and the stem sample's scene laid out for it (straight axis given: the flow is not timed).
std::string mesh_scene(std::size_t triangles, bool compare) {
  const int around = std::max(8, int(std::sqrt(double(triangles) / 2)));
  const int along = std::max(2, int(double(triangles) / (2 * around)));
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "serpentine_bench_mesh";
  std::filesystem::create_directories(dir);
  const std::filesystem::path obj = dir / ("tube_" + std::to_string(triangles) + ".obj");
  if (!std::filesystem::exists(obj)) {
    std::ofstream f(obj);
    for (int j = 0; j < along; ++j)
      for (int i = 0; i < around; ++i) {
        const double t = 2 * kPi * i / around;
        f << "v " << 3 * std::cos(t) << ' ' << 3 * std::sin(t) << ' ' << 60.0 * j / (along - 1) << '\n';
      }
    f << "v 0 0 0\nv 0 0 60\n";
    const int c0 = along * around + 1, c1 = c0 + 1;
    for (int j = 0; j + 1 < along; ++j)
      for (int i = 0; i < around; ++i) {
        const int a = j * around + i + 1, b = j * around + (i + 1) % around + 1;
        f << "f " << a << ' ' << b << ' ' << b + around << "\nf " << a << ' ' << b + around << ' '
          << a + around << '\n';
      }
    for (int i = 0; i < around; ++i) {
      const int a = i + 1, b = (i + 1) % around + 1, top = (along - 1) * around;
      f << "f " << c0 << ' ' << b << ' ' << a << "\nf " << c1 << ' ' << top + a << ' ' << top + b << '\n';
    }
  }
  std::ifstream in(std::string(SERPENTINE_SAMPLES_DIR) + "/mesh_stem_deform.json");
  nlohmann::json scene = nlohmann::json::parse(in);
  scene["structure"] = {{"mesh", obj.string()}, {"axis", {{0, 0, 0}, {0, 0, 60}}}};
  scene["deform"]["compare"] = compare;
  const std::filesystem::path file =
      dir / ("scene_" + std::to_string(triangles) + (compare ? "_c" : "") + ".json");
  std::ofstream(file) << scene.dump();
  return file.string();
}

void BM_MeshStructure(benchmark::State& state) {
  const std::size_t triangles = std::size_t(state.range(0));
  const bool compare = state.range(1) != 0;
  const Scene scene = load_scene(mesh_scene(triangles, compare));
  BuildOptions o;
  o.deform_only = true;
  double deform_s = 0, grid_s = 0;
  std::size_t out_triangles = 0;
  for (auto _ : state) {
    const Illustration ill = build_illustration(scene, o);
    const DeformationFigures& d = *ill.report.deformation;
    deform_s += d.seconds;
    grid_s += d.grid_seconds;
    out_triangles = d.mesh ? d.mesh->triangles_out : 0;
  }
  state.counters["triangles_in"] = double(triangles);
  state.counters["triangles_out"] = double(out_triangles);
  state.counters["deform_s"] = deform_s / double(state.iterations());
  state.counters["grid_s"] = grid_s / double(state.iterations());
}
BENCHMARK(BM_MeshStructure)
    ->ArgsProduct({{1000, 10000, 100000, 1000000}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

void BM_PipelineBentVessel(benchmark::State& state) {
  const std::filesystem::path out = std::filesystem::temp_directory_path() / "serpentine_bench_deform";
  const std::string cmd = std::string(SERPENTINE_BIN) + " -q run " + SERPENTINE_SAMPLES_DIR +
                          "/bent_vessel_sections.json -o " + out.string();
  for (auto _ : state)
    if (std::system(cmd.c_str()) != 0) state.SkipWithError("serpentine run failed");
  std::filesystem::remove_all(out);
}
BENCHMARK(BM_PipelineBentVessel)->Unit(benchmark::kMillisecond)->Iterations(3)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
