// SPDX-License-Identifier: GPL-3.0-or-later
// The exact min-turn path solver against brute force, and its infeasibility reports.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "brute_force_path.h"
#include "serpentine/core/error.h"
#include "serpentine/curve/path.h"

namespace serpentine {
namespace {

// Solves every s,t pair of `g` and compares with brute force; returns the number of feasible pairs.
int compare_all_pairs(const Grid& g) {
  int feasible = 0;
  for (int s = 0; s < g.size(); ++s) {
    if (g.excluded[std::size_t(s)]) continue;
    const std::vector<double> best = test::brute_force_min_turn(g, g.cell(s));
    for (int t = 0; t < g.size(); ++t) {
      if (t == s || g.excluded[std::size_t(t)]) continue;
      SCOPED_TRACE(testing::Message() << g.rows << "x" << g.cols << " s=" << s << " t=" << t);
      if (std::isinf(best[std::size_t(t)])) {
        EXPECT_THROW(min_turn_path(g, g.cell(s), g.cell(t)), InfeasibleError);
        continue;
      }
      ++feasible;
      const PathResult p = min_turn_path(g, g.cell(s), g.cell(t));
      EXPECT_EQ(check_path(g, p.nodes, g.cell(s), g.cell(t)), "");
      EXPECT_NEAR(p.total_turn_rad, best[std::size_t(t)], 1e-9);
      EXPECT_NEAR(total_turn(g, p.nodes), p.total_turn_rad, 1e-9);
      EXPECT_TRUE(p.optimal);
    }
  }
  return feasible;
}

TEST(MinTurnPath, MatchesBruteForceOnAllPairsUpTo4x4) {
  for (int rows = 1; rows <= 4; ++rows)
    for (int cols = 1; cols <= 4; ++cols) {
      if (rows * cols < 2) continue;
      const Grid g = make_grid({0, 0, 100.0 * cols, 100.0 * rows}, rows, cols);
      EXPECT_GT(compare_all_pairs(g), 0);
    }
}

constexpr int kExclusionGrids = 39, kExclusionPairs = 2484;  // of the seeded trials below

TEST(MinTurnPath, MatchesBruteForceWithExclusions) {
  std::mt19937 rng(20261213);
  int grids = 0, pairs = 0;
  for (int trial = 0; trial < 40; ++trial) {
    const int rows = 2 + int(rng() % 3), cols = 2 + int(rng() % 3);
    Grid g = make_grid({0, 0, 100.0 * cols, 100.0 * rows}, rows, cols);
    const int n_excl = 1 + int(rng() % 3);
    for (int k = 0; k < n_excl; ++k) g.excluded[rng() % std::size_t(g.size())] = 1;
    if (g.included_count() < 2 || count_components(g) != 1) continue;
    ++grids;
    pairs += compare_all_pairs(g);
  }
  // The trials are fixed by the seed: this many grids stay connected, with this many solvable
  // pairs, so a change that skipped them all could not pass.
  EXPECT_EQ(grids, kExclusionGrids);
  EXPECT_EQ(pairs, kExclusionPairs);
}

TEST(MinTurnPath, MatchesBruteForceOnRandomNonSquareBoxes) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> size(50, 900);
  for (int trial = 0; trial < 12; ++trial) {
    const int rows = 2 + int(rng() % 3), cols = 2 + int(rng() % 3);
    const Grid g = make_grid({10, 20, 10 + size(rng), 20 + size(rng)}, rows, cols);
    compare_all_pairs(g);
  }
}

TEST(MinTurnPath, ThreeByThreeCornerToCornerIsAnSCurve) {
  // Two 180-degree switchbacks made of four right angles is the optimum on the square 3x3 grid.
  const Grid g = make_grid({0, 0, 300, 300}, 3, 3);
  const PathResult p = min_turn_path(g, {0, 0}, {2, 2});
  EXPECT_NEAR(p.total_turn_rad, 2 * kPi, 1e-12);
}

TEST(MinTurnPath, ReportsInfeasibleRequests) {
  Grid g = make_grid({0, 0, 300, 300}, 3, 3);
  EXPECT_THROW(min_turn_path(g, {0, 0}, {0, 0}), InfeasibleError);
  EXPECT_THROW(min_turn_path(g, {0, 0}, {3, 0}), InfeasibleError);
  exclude_cells(g, {{0, 1}, {1, 1}, {2, 1}});  // a wall cuts the grid in two
  try {
    min_turn_path(g, {0, 0}, {2, 2});
    FAIL() << "expected InfeasibleError";
  } catch (const InfeasibleError& e) {
    EXPECT_EQ(e.field(), "exclude");
    EXPECT_NE(std::string(e.what()).find("2 pieces"), std::string::npos);
  }
  Grid h = make_grid({0, 0, 300, 300}, 3, 3);
  exclude_cells(h, {{1, 1}});
  EXPECT_THROW(min_turn_path(h, {1, 1}, {2, 2}), InfeasibleError);
}

TEST(MinTurnPath, DetectsNoHamiltonianPathOnAConnectedGrid) {
  // A 1x3 strip from an end to the middle cannot visit the far end: connected, but no path.
  const Grid g = make_grid({0, 0, 300, 100}, 1, 3);
  try {
    min_turn_path(g, {0, 0}, {0, 1});
    FAIL() << "expected InfeasibleError";
  } catch (const InfeasibleError& e) {
    EXPECT_EQ(e.field(), "grid");
  }
}

TEST(MinTurnPath, SingleNodeGrid) {
  const Grid g = make_grid({0, 0, 10, 10}, 1, 1);
  const PathResult p = min_turn_path(g, {0, 0}, {0, 0});
  ASSERT_EQ(p.nodes.size(), 1u);
  EXPECT_EQ(p.total_turn_rad, 0.0);
}

TEST(MinTurnPath, CheckPathRejectsCrossingDiagonals) {
  const Grid g = make_grid({0, 0, 200, 200}, 2, 2);
  // (0,0)->(1,1)->(0,1)->(1,0) uses both diagonals of the only square.
  EXPECT_NE(check_path(g, {{0, 0}, {1, 1}, {0, 1}, {1, 0}}, {0, 0}, {1, 0}).find("diagonals"),
            std::string::npos);
  EXPECT_EQ(check_path(g, {{0, 0}, {0, 1}, {1, 1}, {1, 0}}, {0, 0}, {1, 0}), "");
}

}  // namespace
}  // namespace serpentine
