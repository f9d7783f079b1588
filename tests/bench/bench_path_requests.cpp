// SPDX-License-Identifier: GPL-3.0-or-later
// Every request on one grid: each start in the grid's top-left quadrant (the others are its
// mirror images) to every later node, solved one after another, timed one by one. Prints the
// distribution of times, how many requests each route settled and the slowest requests, so that
// "under a second on narrow side 7" is checked on every request rather than on a few.
//   bench_path_requests ROWS COLS [EVERY]   (EVERY = k solves every k-th request only)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <map>
#include <string>
#include <vector>

#include "serpentine/curve/path.h"

using namespace serpentine;

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(stderr, "usage: %s ROWS COLS [EVERY]\n", argv[0]);
    return 2;
  }
  const int rows = std::atoi(argv[1]), cols = std::atoi(argv[2]), every = argc > 3 ? std::atoi(argv[3]) : 1;
  if (rows < 1 || cols < 1 || every < 1) {
    std::fprintf(stderr, "ROWS, COLS and EVERY must be positive\n");
    return 2;
  }
  const Grid g = make_grid({0, 0, 100.0 * cols, 100.0 * rows}, rows, cols);
  struct Run {
    double seconds;
    Cell s, t;
    std::string method;
    double turn_deg;
  };
  std::vector<Run> runs;
  std::map<std::string, int> by_method;
  int k = 0;
  for (int sr = 0; sr < (rows + 1) / 2; ++sr)
    for (int sc = 0; sc < (cols + 1) / 2; ++sc)
      for (int t = g.id({sr, sc}) + 1; t < g.size(); ++t) {
        if (k++ % every) continue;
        const Cell s{sr, sc};
        const auto start = std::chrono::steady_clock::now();
        PathResult p;
        try {
          p = min_turn_path(g, s, g.cell(t));
        } catch (const std::exception& e) {  // a grid too wide, or a request with no path
          std::fprintf(stderr, "%dx%d (%d,%d) -> (%d,%d): %s\n", rows, cols, sr, sc, g.cell(t).row,
                       g.cell(t).col, e.what());
          return 2;
        }
        const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        runs.push_back({dt, s, g.cell(t), p.method, rad_to_deg(p.total_turn_rad)});
        ++by_method[p.method];
      }
  std::sort(runs.begin(), runs.end(), [](const Run& a, const Run& b) { return a.seconds < b.seconds; });
  auto at = [&](double q) {
    return runs[std::min(runs.size() - 1, std::size_t(q * double(runs.size())))].seconds;
  };
  const auto over = std::count_if(runs.begin(), runs.end(), [](const Run& r) { return r.seconds > 1.0; });
  std::printf("%dx%d: %zu requests; seconds: median %.3f, 90%% %.3f, max %.3f; over 1 s: %td\n", rows, cols,
              runs.size(), at(0.5), at(0.9), runs.back().seconds, over);
  for (const auto& [method, n] : by_method) std::printf("  %-16s %d\n", method.c_str(), n);
  std::printf("slowest:\n");
  for (std::size_t i = runs.size(); i-- > 0 && i + 5 >= runs.size();)
    std::printf("  (%d,%d) -> (%d,%d)  %.3f s  %s  %.0f deg\n", runs[i].s.row, runs[i].s.col, runs[i].t.row,
                runs[i].t.col, runs[i].seconds, runs[i].method.c_str(), runs[i].turn_deg);
  return 0;
}
