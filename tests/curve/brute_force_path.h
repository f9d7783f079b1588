// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Brute-force enumeration of every non-crossing Hamiltonian path on a small grid: the independent
// truth the frontier DP is tested against.
#include <limits>
#include <vector>

#include "serpentine/curve/path.h"

namespace serpentine::test {

/// best[t] = minimum total turn over all valid Hamiltonian paths from s to node id t
/// (infinity where none exists).
inline std::vector<double> brute_force_min_turn(const Grid& g, Cell s) {
  const int n = g.size();
  std::vector<double> best(std::size_t(n), std::numeric_limits<double>::infinity());
  std::vector<char> used(std::size_t(n), 0);
  std::vector<int> square(std::size_t(n), 0);  // per square (top-left id): bit 1 '\', bit 2 '/'
  std::vector<int> path{g.id(s)};
  used[std::size_t(g.id(s))] = 1;
  const int target = g.included_count();
  auto turn_at = [&](std::size_t i) {
    return turn_angle(g.position[std::size_t(path[i - 1])], g.position[std::size_t(path[i])],
                      g.position[std::size_t(path[i + 1])]);
  };
  auto dfs = [&](auto&& self, double cost) -> void {
    if (int(path.size()) == target) {
      double& b = best[std::size_t(path.back())];
      if (cost < b) b = cost;
      return;
    }
    const Cell c = g.cell(path.back());
    for (const Cell& d : kDirections) {
      const Cell nb{c.row + d.row, c.col + d.col};
      if (!g.inside(nb) || g.is_excluded(nb) || used[std::size_t(g.id(nb))]) continue;
      int sq = -1, bit = 0;
      if (d.row != 0 && d.col != 0) {
        sq = g.id({std::min(c.row, nb.row), std::min(c.col, nb.col)});
        bit = (d.row == d.col) ? 1 : 2;
        if (square[std::size_t(sq)] & (3 - bit)) continue;
        square[std::size_t(sq)] |= bit;
      }
      used[std::size_t(g.id(nb))] = 1;
      path.push_back(g.id(nb));
      const double add = path.size() >= 3 ? turn_at(path.size() - 2) : 0.0;
      self(self, cost + add);
      path.pop_back();
      used[std::size_t(g.id(nb))] = 0;
      if (sq >= 0) square[std::size_t(sq)] &= ~bit;
    }
  };
  dfs(dfs, 0.0);
  return best;
}

}  // namespace serpentine::test
