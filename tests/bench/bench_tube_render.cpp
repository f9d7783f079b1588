// SPDX-License-Identifier: GPL-3.0-or-later
// Tube generation (triangles per second) and Embree stills (rays per second, seconds per still):
// the 1280x960 demo still at 16 spp, and the same cable tessellated to about a million triangles;
// grain against time: the demo still's RMS difference from a 512-sample render, in 8-bit levels,
// with stratified and with independent occlusion and shadow rays (docs/architecture.md, "Lights");
// the time each look adds to the demo still (docs/architecture.md, "Looks"); and the peer, bare
// Embree on the same triangles with the same rays per sample (BM_BareEmbree, docs/architecture.md,
// "Benchmarks").
#include <benchmark/benchmark.h>
#include <embree3/rtcore.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <fstream>
#include <map>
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

/// BM_Still's throughput by segments, for BM_BareEmbree's ratio.
std::map<std::int64_t, double>& still_mrays() {
  static std::map<std::int64_t, double> m;
  return m;
}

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
  still_mrays()[state.range(0)] = double(stats.rays) / stats.seconds / 1e6;
}
BENCHMARK(BM_Still)->Arg(64)->Arg(384)->Unit(benchmark::kSecond)->Iterations(2)->UseRealTime();

// The peer of the still (issue: stills at least 0.7x bare Embree): the same triangles in one
// Embree scene, the same camera, 1280x960 at 16 samples a pixel in packets of 8, and per hit the
// rays the still casts there: one occlusion ray (cosine-weighted, 0.08 of the scene's size) and a
// shadow ray for each shadow-casting light facing the surface. No shading, no textures, no
// normals interpolated: what Embree alone does for the same rays (packets:0, the same rays one at
// a time with rtcIntersect1 and rtcOccluded1, as the still casts them). `still_to_bare` is BM_Still's
// rays per second over these, from the same run.
void BM_BareEmbree(benchmark::State& state) {
  const Scene s = demo_scene(int(state.range(0)));
  const bool packets = state.range(1) != 0;
  const Assembly a =
      read_gltf_bytes(write_glb(make_tube_assembly(s, make_scene_curve(s)).assembly), "demo.glb");
  RTCDevice device = rtcNewDevice(nullptr);
  RTCScene scene = rtcNewScene(device);
  rtcSetSceneFlags(scene, RTC_SCENE_FLAG_ROBUST);
  std::size_t triangles = 0;
  for (const Part& p : a.parts) {
    if (p.mesh.triangles.empty()) continue;
    RTCGeometry g = rtcNewGeometry(device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                          3 * sizeof(float), p.mesh.positions.size()));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                             3 * sizeof(unsigned), p.mesh.triangles.size()));
    for (std::size_t i = 0; i < p.mesh.positions.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + std::size_t(k)] = float(p.mesh.positions[i][k]);
    for (std::size_t i = 0; i < p.mesh.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) t[3 * i + std::size_t(k)] = unsigned(p.mesh.triangles[i][std::size_t(k)]);
    rtcCommitGeometry(g);
    rtcAttachGeometry(scene, g);
    rtcReleaseGeometry(g);
    triangles += p.mesh.triangles.size();
  }
  rtcCommitScene(scene);
  const auto [lo, hi] = a.bounds();
  const float scale = float((hi - lo).norm());
  std::vector<Vec3> shadow_lights;
  for (const CameraLight& l : camera_lights(a.camera))
    if (l.shadows) shadow_lights.push_back(l.direction);
  const int w = 1280, h = 960, spp = 16;
  const CameraRays camera(a.camera, {w, h});
  const Vec3 eye = a.camera.position;
  std::atomic<std::uint64_t> rays{0};
  double seconds = 0;
  for (auto _ : state) {
    rays = 0;
    const auto t0 = std::chrono::steady_clock::now();
    tbb::parallel_for(tbb::blocked_range<int>(0, h), [&](const tbb::blocked_range<int>& range) {
      std::uint64_t local = 0;
      std::uint32_t rng = 0x9e3779b9u * std::uint32_t(range.begin() + 1);
      auto uniform = [&rng] {
        rng ^= rng << 13, rng ^= rng >> 17, rng ^= rng << 5;
        return float(rng >> 8) * (1.0f / 16777216.0f);
      };
      alignas(32) int valid[8];
      RTCIntersectContext ctx;
      rtcInitIntersectContext(&ctx);
      for (int y = range.begin(); y != range.end(); ++y)
        for (int x = 0; x < w; ++x)
          for (int s0 = 0; s0 < spp; s0 += 8) {
            RTCRayHit8 rh{};
            for (int i = 0; i < 8; ++i) {
              const Vec3 d = camera.direction({x + uniform(), y + uniform()}).normalized();
              valid[i] = -1;
              rh.ray.org_x[i] = float(eye.x()), rh.ray.org_y[i] = float(eye.y()),
              rh.ray.org_z[i] = float(eye.z());
              rh.ray.dir_x[i] = float(d.x()), rh.ray.dir_y[i] = float(d.y()), rh.ray.dir_z[i] = float(d.z());
              rh.ray.tnear[i] = 0, rh.ray.tfar[i] = 1e30f, rh.ray.mask[i] = ~0u;
              rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
            }
            if (packets) {
              rtcIntersect8(valid, scene, &ctx, &rh);
            } else {
              for (int i = 0; i < 8; ++i) {
                RTCRayHit one{};
                one.ray.org_x = rh.ray.org_x[i], one.ray.org_y = rh.ray.org_y[i],
                one.ray.org_z = rh.ray.org_z[i];
                one.ray.dir_x = rh.ray.dir_x[i], one.ray.dir_y = rh.ray.dir_y[i],
                one.ray.dir_z = rh.ray.dir_z[i];
                one.ray.tnear = 0, one.ray.tfar = 1e30f, one.ray.mask = ~0u;
                one.hit.geomID = RTC_INVALID_GEOMETRY_ID;
                rtcIntersect1(scene, &ctx, &one);
                rh.ray.tfar[i] = one.ray.tfar, rh.hit.geomID[i] = one.hit.geomID;
                rh.hit.Ng_x[i] = one.hit.Ng_x, rh.hit.Ng_y[i] = one.hit.Ng_y, rh.hit.Ng_z[i] = one.hit.Ng_z;
              }
            }
            local += 8;
            // The secondary rays of the hits: occlusion first, then each shadow-casting light.
            Vec3 origin[8], normal[8];
            for (int i = 0; i < 8; ++i) {
              valid[i] = rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID ? 0 : -1;
              if (!valid[i]) continue;
              const Vec3 d(rh.ray.dir_x[i], rh.ray.dir_y[i], rh.ray.dir_z[i]);
              Vec3 n = Vec3(rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i]).normalized();
              if (n.dot(d) > 0) n = -n;
              normal[i] = n;
              origin[i] = eye + double(rh.ray.tfar[i]) * d + 1e-4 * scale * n;
            }
            for (int pass = 0; pass <= int(shadow_lights.size()); ++pass) {
              RTCRay8 r{};
              alignas(32) int live[8];
              int count = 0;
              for (int i = 0; i < 8; ++i) {
                live[i] = 0;
                if (!valid[i]) continue;
                const Vec3& n = normal[i];
                Vec3 d;
                if (pass == 0) {  // cosine-weighted about n
                  const Vec3 t =
                      (std::abs(n.x()) < 0.9 ? Vec3::UnitX() : Vec3::UnitY()).cross(n).normalized();
                  const Vec3 b = n.cross(t);
                  const double u1 = uniform(), phi = 2 * M_PI * uniform();
                  d = std::sqrt(u1) * (std::cos(phi) * t + std::sin(phi) * b) + std::sqrt(1 - u1) * n;
                } else {
                  d = shadow_lights[std::size_t(pass - 1)];
                  if (n.dot(d) <= 0) continue;
                }
                live[i] = -1, ++count;
                r.org_x[i] = float(origin[i].x()), r.org_y[i] = float(origin[i].y()),
                r.org_z[i] = float(origin[i].z());
                r.dir_x[i] = float(d.x()), r.dir_y[i] = float(d.y()), r.dir_z[i] = float(d.z());
                r.tnear[i] = 1e-4f * scale, r.tfar[i] = pass == 0 ? 0.08f * scale : 1e30f, r.mask[i] = ~0u;
              }
              if (count == 0) continue;
              if (packets) {
                rtcOccluded8(live, scene, &ctx, &r);
              } else {
                for (int i = 0; i < 8; ++i) {
                  if (!live[i]) continue;
                  RTCRay one{};
                  one.org_x = r.org_x[i], one.org_y = r.org_y[i], one.org_z = r.org_z[i];
                  one.dir_x = r.dir_x[i], one.dir_y = r.dir_y[i], one.dir_z = r.dir_z[i];
                  one.tnear = r.tnear[i], one.tfar = r.tfar[i], one.mask = ~0u;
                  rtcOccluded1(scene, &ctx, &one);
                }
              }
              local += std::uint64_t(count);
            }
          }
      rays += local;
    });
    seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  rtcReleaseScene(scene);
  rtcReleaseDevice(device);
  const double mrays = double(rays) / seconds / 1e6;
  state.counters["triangles"] = double(triangles);
  state.counters["rays"] = double(rays);
  state.counters["Mrays_per_s"] = mrays;
  if (const auto it = still_mrays().find(state.range(0)); it != still_mrays().end())
    state.counters["still_to_bare"] = it->second / mrays;
}
BENCHMARK(BM_BareEmbree)
    ->ArgsProduct({{64, 384}, {1, 0}})
    ->ArgNames({"segments", "packets"})
    ->Unit(benchmark::kSecond)
    ->Iterations(2)
    ->UseRealTime();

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
