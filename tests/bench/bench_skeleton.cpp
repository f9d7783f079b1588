// SPDX-License-Identifier: GPL-3.0-or-later
// The skeleton stage: Lee-Kashyap-Chu thinning of a tube in a 256^3 mask, with scikit-image's
// skeletonize_3d (Debian python3-skimage) timed on the same voxels in the same run; and CGAL's mean
// curvature flow on tube meshes of about 10k, 30k and 100k faces, and on CGAL's own meshes with
// CGAL's example program's call (extract_mean_curvature_flow_skeleton on a Polyhedron_3, as
// simple_mcfskel_example does) as the peer in the same run.
#include <benchmark/benchmark.h>

#include <CGAL/Mean_curvature_flow_skeletonization.h>
#include <CGAL/Polyhedron_3.h>
#include <CGAL/Simple_cartesian.h>
#include <CGAL/extract_mean_curvature_flow_skeleton.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "serpentine/exporters/mesh_read.h"
#include "serpentine/skeleton/skeleton.h"
#include "serpentine/volume/level_set.h"

namespace {

using namespace serpentine;

// Voxels within `radius` of a helix through an n^3 cube (two turns, end to end along z).
std::vector<unsigned char> helix_tube(int n, double radius) {
  std::vector<unsigned char> v(std::size_t{1} * std::size_t(n) * std::size_t(n) * std::size_t(n), 0);
  const double c = (n - 1) / 2.0, a = 0.3 * n, margin = radius + 2;
  std::vector<Vec3> curve;
  for (int s = 0; s <= 2000; ++s) {
    const double t = 4 * kPi * s / 2000;
    curve.emplace_back(c + a * std::cos(t), c + a * std::sin(t), margin + (n - 1 - 2 * margin) * s / 2000.0);
  }
  const int r = int(std::ceil(radius));
  for (const Vec3& p : curve)
    for (int k = -r; k <= r; ++k)
      for (int j = -r; j <= r; ++j)
        for (int i = -r; i <= r; ++i) {
          if (i * i + j * j + k * k > radius * radius) continue;
          const int x = int(std::lround(p.x())) + i, y = int(std::lround(p.y())) + j,
                    z = int(std::lround(p.z())) + k;
          if (x >= 0 && y >= 0 && z >= 0 && x < n && y < n && z < n)
            v[std::size_t(x) + std::size_t(n) * (std::size_t(y) + std::size_t(n) * std::size_t(z))] = 1;
        }
  return v;
}

// scikit-image's skeletonize_3d on the same voxels: seconds and skeleton voxels, or {-1, -1}.
std::pair<double, double> skimage_thinning(const std::vector<unsigned char>& voxels, int n) {
  const auto dir = std::filesystem::temp_directory_path();
  const auto raw = dir / "serpentine_bench_mask.raw", script = dir / "serpentine_bench_skimage.py";
  std::ofstream(raw, std::ios::binary)
      .write(reinterpret_cast<const char*>(voxels.data()), std::streamsize(voxels.size()));
  std::ofstream(script) << "import sys, time, numpy as np\n"
                           "from skimage.morphology import skeletonize_3d\n"
                           "n = int(sys.argv[2])\n"
                           "m = np.fromfile(sys.argv[1], dtype=np.uint8).reshape((n, n, n))\n"
                           "t = time.perf_counter(); s = skeletonize_3d(m); t = time.perf_counter() - t\n"
                           "print(t, int((s > 0).sum()))\n";
  // Debian's interpreter, where python3-skimage is (a python3 earlier on PATH may not have it).
  const std::string python = std::filesystem::exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  const std::string cmd =
      python + " " + script.string() + " " + raw.string() + " " + std::to_string(n) + " 2>/dev/null";
  std::pair<double, double> out{-1, -1};
  if (FILE* p = popen(cmd.c_str(), "r")) {
    if (std::fscanf(p, "%lf %lf", &out.first, &out.second) != 2) out = {-1, -1};
    pclose(p);
  }
  std::filesystem::remove(raw);
  std::filesystem::remove(script);
  return out;
}

void BM_Thinning256(benchmark::State& state) {
  const int n = 256;
  const std::vector<unsigned char> mask = helix_tube(n, double(state.range(0)));
  std::size_t kept = 0;
  for (auto _ : state) {
    std::vector<unsigned char> v = mask;
    thin_voxels(v, {n, n, n});
    kept = std::size_t(std::count(v.begin(), v.end(), 1));
    benchmark::DoNotOptimize(v.data());
  }
  state.counters["mask_voxels"] = double(std::count(mask.begin(), mask.end(), 1));
  state.counters["skeleton_voxels"] = double(kept);
  const auto [seconds, skimage_voxels] = skimage_thinning(mask, n);
  state.counters["skimage_s"] = seconds;  // -1: python3-skimage is not installed
  state.counters["skimage_voxels"] = skimage_voxels;
}
BENCHMARK(BM_Thinning256)->Arg(6)->Arg(12)->Unit(benchmark::kMillisecond)->Iterations(1);

// A tube mesh from the level set of a helix tube on a grid of `n`^3 voxels (faces grow with n^2).
TriangleMesh tube_mesh(int n) {
  const std::vector<unsigned char> v = helix_tube(n, 0.06 * n);
  Volume mask;
  mask.geometry.dims = {n, n, n};
  mask.type = ScalarType::u8;
  mask.values.assign(v.begin(), v.end());
  return mesh_level_set(level_set_from_mask(mask));
}

void BM_MeanCurvatureFlow(benchmark::State& state) {
  const TriangleMesh mesh = tube_mesh(int(state.range(0)));
  std::size_t nodes = 0;
  int iterations = 0;
  for (auto _ : state) {
    const McfResult r = mcf_skeleton(mesh, {}, "bench");
    nodes = r.graph.nodes.size();
    iterations = r.iterations;
  }
  state.counters["faces"] = double(mesh.triangles.size());
  state.counters["nodes"] = double(nodes);
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_MeanCurvatureFlow)->Arg(53)->Arg(84)->Arg(150)->Unit(benchmark::kMillisecond)->Iterations(1);

// CGAL's meshes (libcgal-dev's data.tar.gz, extracted once). Arg 0: the mesh; arg 1: 0 for
// mcf_skeleton (repair, deterministic order, time limit), 1 for CGAL's example program's call.
const char* const kCgalMeshes[] = {"hand", "cactus", "femur", "elephant"};

std::filesystem::path cgal_mesh(const char* name) {
  const std::filesystem::path dir = std::filesystem::temp_directory_path() / "serpentine_bench_cgal";
  const std::filesystem::path file = dir / "data/meshes" / (std::string(name) + ".off");
  if (!std::filesystem::exists(file)) {
    std::filesystem::create_directories(dir);
    const std::string cmd = "tar -xzf /usr/share/doc/libcgal-dev/data.tar.gz -C " + dir.string() +
                            " data/meshes/" + name + ".off";
    if (std::system(cmd.c_str()) != 0) return {};
  }
  return file;
}

void BM_FlowOnCgalMeshes(benchmark::State& state) {
  const std::filesystem::path file = cgal_mesh(kCgalMeshes[state.range(0)]);
  if (file.empty()) {
    state.SkipWithError("libcgal-dev's data.tar.gz is missing");
    return;
  }
  state.SetLabel(std::string(kCgalMeshes[state.range(0)]) +
                 (state.range(1) == 0 ? " ours" : " CGAL's example"));
  std::size_t nodes = 0;
  if (state.range(1) == 0) {
    const TriangleMesh mesh = read_mesh_soup(file);
    for (auto _ : state) nodes = mcf_skeleton(mesh, {}, "bench").graph.nodes.size();
  } else {
    using Kernel = CGAL::Simple_cartesian<double>;
    using Polyhedron = CGAL::Polyhedron_3<Kernel>;
    using Skeleton = CGAL::Mean_curvature_flow_skeletonization<Polyhedron>::Skeleton;
    Polyhedron mesh;
    std::ifstream in(file);
    in >> mesh;
    for (auto _ : state) {
      Skeleton skeleton;
      CGAL::extract_mean_curvature_flow_skeleton(mesh, skeleton);
      nodes = boost::num_vertices(skeleton);
    }
  }
  state.counters["nodes"] = double(nodes);
}
BENCHMARK(BM_FlowOnCgalMeshes)
    ->ArgsProduct({{0, 1, 2, 3}, {0, 1}})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(3);

}  // namespace

BENCHMARK_MAIN();
