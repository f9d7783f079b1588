// SPDX-License-Identifier: GPL-3.0-or-later
// Turning angles and path validity, shared by the solver, the tests and the metrics.
#include <cmath>
#include <cstdio>
#include <set>
#include <string>
#include <utility>

#include "serpentine/curve/path.h"

namespace serpentine {

double turn_angle(const Vec2& a, const Vec2& b, const Vec2& c) {
  const Vec2 u = b - a, v = c - b;
  const double cross = u.x() * v.y() - u.y() * v.x();
  return std::atan2(std::abs(cross), u.dot(v));
}

double total_turn(const Grid& grid, const std::vector<Cell>& nodes) {
  double sum = 0;
  for (std::size_t i = 1; i + 1 < nodes.size(); ++i)
    sum += turn_angle(grid.position[std::size_t(grid.id(nodes[i - 1]))],
                      grid.position[std::size_t(grid.id(nodes[i]))],
                      grid.position[std::size_t(grid.id(nodes[i + 1]))]);
  return sum;
}

namespace {
std::string describe(Cell c) { return "(" + cell_text(c) + ")"; }
}  // namespace

std::string check_path(const Grid& grid, const std::vector<Cell>& nodes, Cell s, Cell t) {
  if (nodes.empty()) return "the path is empty";
  if (nodes.front() != s) return "the path does not start at " + describe(s);
  if (nodes.back() != t) return "the path does not end at " + describe(t);
  std::vector<int> visits(std::size_t(grid.size()), 0);
  std::set<std::pair<int, int>> diagonals;  // (upper node id, lower node id)
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const Cell c = nodes[i];
    if (!grid.inside(c)) return "node " + describe(c) + " is outside the grid";
    if (grid.is_excluded(c)) return "node " + describe(c) + " is excluded";
    if (++visits[std::size_t(grid.id(c))] > 1) return "node " + describe(c) + " is visited twice";
    if (i == 0) continue;
    const Cell p = nodes[i - 1];
    const int dr = c.row - p.row, dc = c.col - p.col;
    if (std::abs(dr) > 1 || std::abs(dc) > 1 || (dr == 0 && dc == 0))
      return "step " + describe(p) + "->" + describe(c) + " is not between neighbours";
    if (dr != 0 && dc != 0) {
      const Cell up = dr > 0 ? p : c, down = dr > 0 ? c : p;
      diagonals.emplace(grid.id(up), grid.id(down));
    }
  }
  for (int id = 0; id < grid.size(); ++id)
    if (!grid.excluded[std::size_t(id)] && visits[std::size_t(id)] == 0)
      return "node " + describe(grid.cell(id)) + " is not visited";
  for (const auto& [up, down] : diagonals) {
    const Cell a = grid.cell(up), b = grid.cell(down);
    if (b.col != a.col + 1) continue;  // look at each square once, from its down-right diagonal
    if (diagonals.count({grid.id({a.row, a.col + 1}), grid.id({b.row, b.col - 1})}))
      return "both diagonals of the square at " + describe(a) + " are used (the path crosses itself)";
  }
  return {};
}

std::string optimality_text(const PathResult& p) {
  if (p.optimal) return "optimal";
  char bound[64];
  std::snprintf(bound, sizeof bound, "%.1f", rad_to_deg(p.lower_bound_rad));
  return std::string("best found; proven lower bound ") + bound + " deg";
}

}  // namespace serpentine
