// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The minimum-total-turning-angle Hamiltonian path through the grid (thesis section 3.2,
/// SPEC section 1): s to t through every non-excluded node, never using both diagonals of a square.

#include <cstddef>
#include <string>
#include <vector>

#include "serpentine/curve/grid.h"

namespace serpentine {

class Progress;

/// Limits of the exact solver.
struct PathOptions {
  /// Largest number of frontier states kept for one node; beyond it the solver gives up with an
  /// InputError rather than exhaust memory.
  std::size_t max_states_per_node = 20'000'000;
};

/// A solved path.
struct PathResult {
  std::vector<Cell> nodes;      ///< s ... t, every non-excluded node once
  double total_turn_rad = 0;    ///< sum of turning angles at the interior nodes, radians
  bool optimal = true;          ///< proven optimum (the frontier DP is exact)
  std::size_t states = 0;       ///< frontier states created over the whole run
  std::size_t peak_states = 0;  ///< largest number of states kept for one node
};

/// Turning angle at `b` between the edges a→b and b→c, radians in [0, π] (0 = straight on).
double turn_angle(const Vec2& a, const Vec2& b, const Vec2& c);

/// Total turning angle of `nodes` through the grid's node positions, radians.
double total_turn(const Grid& grid, const std::vector<Cell>& nodes);

/// Checks a path: starts at s, ends at t, visits every non-excluded node exactly once and no
/// excluded node, steps between 8-neighbours, never uses both diagonals of one grid square.
/// @return an empty string when valid, otherwise what is wrong.
std::string check_path(const Grid& grid, const std::vector<Cell>& nodes, Cell s, Cell t);

/// The exact minimum-turn Hamiltonian path from `s` to `t`.
///
/// A frontier ("plug") dynamic program over the grid in row-major order along its narrower side:
/// a state records, for each edge that crosses the frontier, the label of the path fragment it
/// belongs to (canonically renumbered; one label marks fragments that end in s or t). The turn at
/// a node is charged when the node is processed, since both its edges are known then; the two
/// diagonals of a square are compared when the second is chosen. Cost is O(cells × states).
/// \code
///   Grid g = make_grid({0, 0, 400, 300}, 3, 4);
///   PathResult p = min_turn_path(g, {0, 0}, {2, 3});
/// \endcode
/// @throw InfeasibleError when s or t is excluded or outside, s == t on a grid of more than one
///        node, the non-excluded nodes fall apart into several pieces, or no Hamiltonian path exists
/// @throw InputError when the narrow side exceeds 9 or a node needs more than
///        `options.max_states_per_node` states
PathResult min_turn_path(const Grid& grid, Cell s, Cell t, const PathOptions& options = {},
                         Progress* progress = nullptr);

}  // namespace serpentine
