// SPDX-License-Identifier: GPL-3.0-or-later
// Tube generation (triangles per second) and Embree stills (rays per second, seconds per still):
// the 1280x960 demo still at 16 spp, and the same cable tessellated to about a million triangles;
// grain against time: the demo still's RMS difference from a 512-sample render, in 8-bit levels,
// with stratified and with independent occlusion and shadow rays (docs/architecture.md, "Lights");
// the time each look adds to the demo still (docs/architecture.md, "Looks").
#include <benchmark/benchmark.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "serpentine/exporters/gltf.h"
#include "serpentine/model/assembly.h"
#include "serpentine/render/still.h"

namespace {

using namespace serpentine;

Scene demo_scene(int segments) {
  std::ifstream in(std::string(SERPENTINE_SAMPLES_DIR) + "/demo_coax.json");
  std::stringstream text;
  text << in.rdbuf();
  Scene s = parse_scene(text.str(), "demo_coax.json");
  s.tube.segments = segments;
  return s;
}

void BM_TubeGeneration(benchmark::State& state) {
  const Scene s = demo_scene(int(state.range(0)));
  const SnakingCurve curve = make_scene_curve(s);
  std::size_t triangles = 0;
  for (auto _ : state) {
    const TubeAssembly t = make_tube_assembly(s, curve);
    triangles = t.assembly.triangle_count();
    benchmark::DoNotOptimize(triangles);
  }
  state.counters["triangles"] = double(triangles);
  state.counters["triangles_per_s"] =
      benchmark::Counter(double(triangles), benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_TubeGeneration)->Arg(64)->Arg(384)->Unit(benchmark::kMillisecond);

void BM_Still(benchmark::State& state) {
  const Scene s = demo_scene(int(state.range(0)));
  const Assembly a =
      read_gltf_bytes(write_glb(make_tube_assembly(s, make_scene_curve(s)).assembly), "demo.glb");
  StillOptions o;
  o.width = 1280, o.height = 960, o.spp = 16;
  StillStats stats;
  for (auto _ : state) benchmark::DoNotOptimize(render_still(a, o, &stats).pixels.data());
  state.counters["triangles"] = double(stats.triangles);
  state.counters["rays"] = double(stats.rays);
  state.counters["Mrays_per_s"] = double(stats.rays) / stats.seconds / 1e6;
  state.counters["seconds"] = stats.seconds;
}
BENCHMARK(BM_Still)->Arg(64)->Arg(384)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();

/// The demo assembly as the still sees it (read back from its GLB).
const Assembly& demo_assembly() {
  static const Assembly a = [] {
    const Scene s = demo_scene(64);
    return read_gltf_bytes(write_glb(make_tube_assembly(s, make_scene_curve(s)).assembly), "demo.glb");
  }();
  return a;
}

StillOptions small(int spp, bool stratified) {
  StillOptions o;
  o.width = 256, o.height = 192, o.spp = spp, o.stratified = stratified, o.seed = 3;
  return o;
}

void BM_StillGrain(benchmark::State& state) {
  static const RgbaImage reference = render_still(demo_assembly(), small(512, true));
  const StillOptions o = small(int(state.range(0)), state.range(1) != 0);
  RgbaImage img;
  StillStats stats;
  for (auto _ : state) img = render_still(demo_assembly(), o, &stats);
  double sum = 0;
  for (std::size_t i = 0; i < img.pixels.size(); ++i) {
    const double d = double(img.pixels[i]) - double(reference.pixels[i]);
    sum += d * d;
  }
  state.counters["rms_levels"] = std::sqrt(sum / double(img.pixels.size()));
  state.counters["seconds"] = stats.seconds;
}
BENCHMARK(BM_StillGrain)
    ->ArgsProduct({{4, 16, 64}, {1, 0}})
    ->ArgNames({"spp", "stratified"})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

// The looks' cost (docs/architecture.md, "Looks"): the 1280x960 demo still at 16 spp plain, with
// outlines, depth cueing, the ground, and all three; `to_plain` is the time over the plain still's
// in the same run.
void BM_StillLooks(benchmark::State& state) {
  static double plain_seconds = 0;
  StillOptions o;
  o.width = 1280, o.height = 960, o.spp = 16;
  const int look = int(state.range(0));
  if (look == 1 || look == 4) o.look.outline_px = 1.5;
  if (look == 2 || look == 4) o.look.depth_cue = 0.6;
  if (look == 3 || look == 4) o.look.ground = 0.5;
  StillStats stats;
  for (auto _ : state) benchmark::DoNotOptimize(render_still(demo_assembly(), o, &stats).pixels.data());
  if (look == 0) plain_seconds = stats.seconds;
  state.counters["seconds"] = stats.seconds;
  state.counters["rays"] = double(stats.rays);
  if (plain_seconds > 0) state.counters["to_plain"] = stats.seconds / plain_seconds;
}
BENCHMARK(BM_StillLooks)
    ->DenseRange(0, 4)
    ->ArgName("look")  // 0 plain, 1 outline, 2 depth cue, 3 ground, 4 all
    ->Unit(benchmark::kSecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
