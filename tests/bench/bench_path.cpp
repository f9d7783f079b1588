// SPDX-License-Identifier: GPL-3.0-or-later
// The exact min-turn path solver on square grids 3x3 to 6x6 and on grids whose narrow side is 5,
// corner to opposite corner (or to the adjacent corner where parity leaves no other path shape).
// Reports frontier states created and the largest layer as counters.
#include <benchmark/benchmark.h>

#include "serpentine/curve/path.h"

namespace {

void solve(benchmark::State& state, int rows, int cols) {
  const serpentine::Grid g = serpentine::make_grid({0, 0, 100.0 * cols, 100.0 * rows}, rows, cols);
  serpentine::PathResult p;
  for (auto _ : state) {
    p = serpentine::min_turn_path(g, {0, 0}, {rows - 1, cols - 1});
    benchmark::DoNotOptimize(p.total_turn_rad);
  }
  state.counters["states"] = double(p.states);
  state.counters["peak_states"] = double(p.peak_states);
  state.counters["turn_deg"] = serpentine::rad_to_deg(p.total_turn_rad);
  state.SetLabel(std::to_string(rows) + "x" + std::to_string(cols));
}

void BM_SquareGrid(benchmark::State& state) { solve(state, int(state.range(0)), int(state.range(0))); }
BENCHMARK(BM_SquareGrid)->DenseRange(3, 6)->Unit(benchmark::kMillisecond);

void BM_NarrowSideFive(benchmark::State& state) { solve(state, int(state.range(0)), 5); }
BENCHMARK(BM_NarrowSideFive)->Arg(5)->Arg(8)->Arg(12)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
