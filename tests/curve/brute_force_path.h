// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// Brute-force enumeration of every non-crossing Hamiltonian path on a small grid: the independent
// truth the frontier DP is tested against.
#include <algorithm>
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

/// The least total turn of any set of grid edges in which s and t have degree 1, every other
/// included node degree 2 and no square has both diagonals: a path from s to t plus any number of
/// disjoint cycles, the relaxation's feasible set, by enumeration (infinity where none exists).
inline double brute_force_path_plus_cycles(const Grid& g, Cell s, Cell t) {
  const int n = g.size();
  const Cell out[4] = {
      {0, 1}, {1, 1}, {1, 0}, {1, -1}};  // E, SE, S, SW: each edge once, from its earlier node
  std::vector<std::vector<int>> nb(static_cast<std::size_t>(n));
  std::vector<char> se(static_cast<std::size_t>(n), 0);  // the SE edge of a node is used
  auto need = [&](int id) {
    const Cell c = g.cell(id);
    return g.is_excluded(c) ? 0 : (c == s || c == t) ? 1 : 2;
  };
  double best = std::numeric_limits<double>::infinity();
  auto dfs = [&](auto&& self, int u, double cost) -> void {
    if (u == n) {
      best = std::min(best, cost);
      return;
    }
    const Cell cu = g.cell(u);
    for (unsigned mask = 0; mask < 16; ++mask) {
      std::vector<int> targets;
      bool ok = true;
      for (int j = 0; j < 4 && ok; ++j) {
        if (!(mask & (1u << j))) continue;
        const Cell to{cu.row + out[j].row, cu.col + out[j].col};
        ok = g.inside(to) && int(nb[std::size_t(g.id(to))].size()) < need(g.id(to));
        if (ok && j == 3) ok = !se[std::size_t(g.id({cu.row, cu.col - 1}))];  // the square's other diagonal
        if (ok) targets.push_back(g.id(to));
      }
      if (!ok || int(nb[std::size_t(u)].size() + targets.size()) != need(u)) continue;
      std::vector<int> mine = nb[std::size_t(u)];
      mine.insert(mine.end(), targets.begin(), targets.end());
      const double turn = mine.size() == 2
                              ? turn_angle(g.position[std::size_t(mine[0])], g.position[std::size_t(u)],
                                           g.position[std::size_t(mine[1])])
                              : 0.0;
      for (int v : targets) nb[std::size_t(v)].push_back(u);
      se[std::size_t(u)] = (mask & 2u) != 0;
      self(self, u + 1, cost + turn);
      se[std::size_t(u)] = 0;
      for (int v : targets) nb[std::size_t(v)].pop_back();
    }
  };
  dfs(dfs, 0, 0.0);
  return best;
}

}  // namespace serpentine::test
