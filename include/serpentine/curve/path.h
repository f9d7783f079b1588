// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The minimum-total-turning-angle Hamiltonian path through the grid (thesis section 3.2;
/// docs/paths.md): s to t through every non-excluded node, never using both diagonals of a square.

#include <cstddef>
#include <string>
#include <vector>

#include "serpentine/curve/grid.h"

namespace serpentine {

class Progress;

/// Limits of the solver.
struct PathOptions {
  /// Seconds the search may take; 0 for no limit. The relaxation may take half of it and the exact
  /// search the rest. When it runs out (or the state limit or memory budget is reached), the solver
  /// gives the anytime answer: the best path a beam search finds and a proven lower bound from the
  /// relaxation, when it finished (see min_turn_path).
  double time_limit_s = 60;
  /// Bytes the relaxation and the exact search may hold; 0 for 80% of what the machine has free
  /// (memory_available). Past it, as past the time limit, the anytime answer.
  std::size_t memory_budget_bytes = 0;
  /// Largest number of frontier states kept for one node by the exact search.
  std::size_t max_states_per_node = 50'000'000;
  /// States per node the beam keeps, ranked by their cost plus the relaxation's cost-to-go
  /// (widened up to 64x when the exact search gives up and no path was found).
  std::size_t beam_width = 2'000;
  /// Try the bounds (relaxation and beam) before the exact search; false forces the exact search.
  bool bounds_first = true;
  /// Run the full exact search when the bounds do not meet; false gives the anytime answer at once
  /// (the beam's path and the relaxation's bound).
  bool exact_search = true;
};

/// A solved path.
struct PathResult {
  std::vector<Cell> nodes;       ///< s ... t, every non-excluded node once
  double total_turn_rad = 0;     ///< sum of turning angles at the interior nodes, radians
  bool optimal = true;           ///< proven optimum
  double lower_bound_rad = 0;    ///< proven lower bound on the optimum (= total_turn_rad when optimal)
  std::string method = "exact";  ///< "bounds" (a beam's path met the relaxation's bound), "exact"
                                 ///< (the full search), or "beam+relaxation" (the anytime answer)
  std::size_t states = 0;        ///< frontier states created over the whole run
  std::size_t peak_states = 0;   ///< largest number of states kept for one node
};

/// Turning angle at `b` between the edges a→b and b→c, radians in [0, π] (0 = straight on).
double turn_angle(const Vec2& a, const Vec2& b, const Vec2& c);

/// Total turning angle of `nodes` through the grid's node positions, radians.
double total_turn(const Grid& grid, const std::vector<Cell>& nodes);

/// Checks a path: starts at s, ends at t, visits every non-excluded node exactly once and no
/// excluded node, steps between 8-neighbours, never uses both diagonals of one grid square.
/// @return an empty string when valid, otherwise what is wrong.
std::string check_path(const Grid& grid, const std::vector<Cell>& nodes, Cell s, Cell t);

/// "optimal", or for an anytime answer "best found; proven lower bound X deg" (for logs).
std::string optimality_text(const PathResult& p);

/// The exact minimum-turn Hamiltonian path from `s` to `t`.
///
/// A frontier ("plug") dynamic program over the grid in row-major order along its narrower side:
/// a state records, for each edge that crosses the frontier, the label of the path fragment it
/// belongs to (canonically renumbered; one label marks fragments that end in s or t). The turn at
/// a node is charged when the node is processed, since both its edges are known then; the two
/// diagonals of a square are compared when the second is chosen. Cost is O(cells × states).
///
/// Two variants of the same program bound the optimum first. The relaxation forgets which
/// fragment an edge belongs to, so that a state is only which frontier slots hold an edge: it
/// admits a path plus disjoint cycles, and its optimum is a proven lower bound. It runs on the
/// grid turned by 180 degrees and keeps its layers, which makes it a cost-to-go: the least turning
/// any relaxed completion of a frontier needs. The beam keeps the states whose cost plus
/// cost-to-go is smallest: a valid path, so an upper bound. When they meet, the beam's path is a
/// proven optimum (`method` "bounds"). Otherwise the full exact search runs, pruned by both; when
/// it exceeds `options.time_limit_s` or its state limit, the best path found is returned with
/// `optimal` false and the relaxation's bound in `lower_bound_rad`.
/// \code
///   Grid g = make_grid({0, 0, 400, 300}, 3, 4);
///   PathResult p = min_turn_path(g, {0, 0}, {2, 3});
/// \endcode
/// @throw InfeasibleError when s or t is excluded or outside, s == t on a grid of more than one
///        node, the non-excluded nodes fall apart into several pieces, or no Hamiltonian path exists
/// @throw InputError when the narrow side exceeds 9, or when neither the exact search nor the beam
///        finds a path within the limits
/// @param progress when given, counts path_progress_steps(grid.size()) steps
PathResult min_turn_path(const Grid& grid, Cell s, Cell t, const PathOptions& options = {},
                         Progress* progress = nullptr);

/// Steps min_turn_path reports on a grid of `nodes` nodes: one per node for the relaxation, then one
/// per node for the exact search (skipped when the bounds meet).
inline std::size_t path_progress_steps(int nodes) { return 2 * std::size_t(nodes); }

}  // namespace serpentine
