// SPDX-License-Identifier: GPL-3.0-or-later
// The min-turn path solver on grids 3x3 to 8x8 and 7x12 (narrow side first, as the solver sees it):
// corner to opposite corner, corner to adjacent corner and along the long side (where the
// relaxation's bound may not meet the optimum and the exact search must decide), an anytime
// answer, and the first exact solver's figures where it runs (bench_path_requests times every
// request of one grid). Counters: frontier states created, the largest layer, the turn found, the
// bound, and the case's own peak resident memory.
#include <benchmark/benchmark.h>
#include <sys/resource.h>

#include <cstdio>

#include "../curve/reference_path_solver.h"
#include "serpentine/curve/path.h"

namespace {

using namespace serpentine;

// The process's peak resident size since the last reset_peak_rss(), from /proc (Linux resets the
// high-water mark when "5" is written to clear_refs); the lifetime peak elsewhere.
void reset_peak_rss() {
  if (std::FILE* f = std::fopen("/proc/self/clear_refs", "w")) {
    std::fputs("5", f);
    std::fclose(f);
  }
}
double peak_rss_mb() {
  if (std::FILE* f = std::fopen("/proc/self/status", "r")) {
    char line[256];
    double kb = -1;
    while (std::fgets(line, sizeof line, f))
      if (std::sscanf(line, "VmHWM: %lf kB", &kb) == 1) break;
    std::fclose(f);
    if (kb >= 0) return kb / 1024.0;
  }
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

template <class Solve>
void run(benchmark::State& state, int rows, int cols, Cell t, Solve solve) {
  const Grid g = make_grid({0, 0, 100.0 * cols, 100.0 * rows}, rows, cols);
  PathResult p;
  reset_peak_rss();
  for (auto _ : state) {
    p = solve(g, Cell{0, 0}, t);
    benchmark::DoNotOptimize(p.nodes.data());
  }
  state.counters["states"] = double(p.states);
  state.counters["peak_states"] = double(p.peak_states);
  state.counters["turn_deg"] = rad_to_deg(total_turn(g, p.nodes));  // recomputed from the path itself
  state.counters["lower_bound_deg"] = rad_to_deg(p.lower_bound_rad);
  state.counters["peak_rss_MB"] = peak_rss_mb();
  state.SetLabel(std::to_string(cols) + "x" + std::to_string(rows) + " " + p.method);
}

PathResult solve(const Grid& g, Cell s, Cell t) { return min_turn_path(g, s, t); }

// Grids are rows x 7 or 8 wide; state.range(0) = rows, range(1) = width.
void BM_CornerToOppositeCorner(benchmark::State& state) {
  const int r = int(state.range(0)), c = int(state.range(1));
  run(state, r, c, {r - 1, c - 1}, solve);
}
BENCHMARK(BM_CornerToOppositeCorner)
    ->Args({3, 3})
    ->Args({5, 5})
    ->Args({6, 6})
    ->Args({7, 7})
    ->Args({12, 7})
    ->Args({8, 8})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->ReportAggregatesOnly(false)
    ->UseRealTime();

void BM_CornerToAdjacentCorner(benchmark::State& state) {
  const int r = int(state.range(0)), c = int(state.range(1));
  run(state, r, c, {0, c - 1}, solve);
}
BENCHMARK(BM_CornerToAdjacentCorner)
    ->Args({5, 5})
    ->Args({6, 6})
    ->Args({7, 7})
    ->Args({12, 7})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->UseRealTime();

// From one end of the long side to the other: on 7x12 the request the previous release took 1.7 s for.
void BM_AlongTheLongSide(benchmark::State& state) {
  const int r = int(state.range(0)), c = int(state.range(1));
  run(state, r, c, {r - 1, 0}, solve);
}
BENCHMARK(BM_AlongTheLongSide)
    ->Args({12, 7})
    ->Args({8, 8})
    ->Unit(benchmark::kMillisecond)
    ->Repetitions(3)
    ->UseRealTime();

// A limit shorter than the relaxation: the exact search gets no time, the answer is the guided
// beam's path and the relaxation's bound (7x7 between adjacent corners: a gap of 90 degrees).
void BM_AnytimeTwentiethOfASecond(benchmark::State& state) {
  const int r = int(state.range(0)), c = int(state.range(1));
  run(state, r, c, {0, c - 1}, [](const Grid& g, Cell s, Cell t) {
    PathOptions o;
    o.time_limit_s = 0.05;
    return min_turn_path(g, s, t, o);
  });
}
BENCHMARK(BM_AnytimeTwentiethOfASecond)
    ->Args({7, 7})
    ->Args({8, 8})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

void BM_PreviousExactSolver(benchmark::State& state) {
  const int r = int(state.range(0)), c = int(state.range(1));
  run(state, r, c, {r - 1, c - 1},
      [](const Grid& g, Cell s, Cell t) { return test::reference_min_turn_path(g, s, t); });
}
BENCHMARK(BM_PreviousExactSolver)
    ->Args({5, 5})
    ->Args({6, 6})
    ->Args({7, 7})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
