// SPDX-License-Identifier: GPL-3.0-or-later
// The solver at scale: the optimized program against the first exact solver (kept verbatim in
// reference_path_solver.cpp) and brute force, each of its routes on its own, and the anytime
// answer's bounds.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "brute_force_path.h"
#include "reference_path_solver.h"
#include "serpentine/core/error.h"
#include "serpentine/curve/path.h"

namespace serpentine {
namespace {

PathOptions exact_only() {
  PathOptions o;
  o.bounds_first = false;
  return o;
}

TEST(PathScale, ExactSearchAloneMatchesBruteForce) {
  for (const auto& [rows, cols] : {std::pair{3, 4}, std::pair{4, 4}, std::pair{2, 5}}) {
    const Grid g = make_grid({0, 0, 90.0 * cols, 130.0 * rows}, rows, cols);
    for (int s = 0; s < g.size(); ++s) {
      const auto best = test::brute_force_min_turn(g, g.cell(s));
      for (int t = 0; t < g.size(); ++t) {
        if (t == s || std::isinf(best[std::size_t(t)])) continue;
        const PathResult p = min_turn_path(g, g.cell(s), g.cell(t), exact_only());
        EXPECT_EQ(p.method, "exact");
        EXPECT_NEAR(p.total_turn_rad, best[std::size_t(t)], 1e-9)
            << rows << "x" << cols << " " << s << "->" << t;
        EXPECT_EQ(check_path(g, p.nodes, g.cell(s), g.cell(t)), "");
      }
    }
  }
}

TEST(PathScale, MatchesThePreviousExactSolverOnLargerGrids) {
  std::mt19937 rng(11);
  int compared = 0, by_bounds = 0;
  for (const auto& [rows, cols] : {std::pair{5, 5}, std::pair{6, 5}, std::pair{4, 7}}) {
    Grid g = make_grid({0, 0, 100.0 * cols, 80.0 * rows}, rows, cols);
    for (int trial = 0; trial < 14; ++trial) {
      Grid h = g;
      if (trial % 2) h.excluded[rng() % std::size_t(h.size())] = 1;
      const Cell s = h.cell(int(rng() % std::size_t(h.size()))),
                 t = h.cell(int(rng() % std::size_t(h.size())));
      if (s == t || h.is_excluded(s) || h.is_excluded(t) || count_components(h) != 1) continue;
      PathResult ref;
      try {
        ref = test::reference_min_turn_path(h, s, t);
      } catch (const InfeasibleError&) {
        EXPECT_THROW(min_turn_path(h, s, t), InfeasibleError);
        EXPECT_THROW(min_turn_path(h, s, t, exact_only()), InfeasibleError);
        continue;
      }
      const PathResult fast = min_turn_path(h, s, t), exact = min_turn_path(h, s, t, exact_only());
      EXPECT_NEAR(fast.total_turn_rad, ref.total_turn_rad, 1e-9);
      EXPECT_NEAR(exact.total_turn_rad, ref.total_turn_rad, 1e-9);
      EXPECT_TRUE(fast.optimal);
      EXPECT_EQ(exact.states, ref.states) << "the same program must visit the same states";
      EXPECT_EQ(check_path(h, fast.nodes, s, t), "");
      ++compared;
      by_bounds += fast.method == "bounds";
    }
  }
  EXPECT_GT(compared, 20);
  EXPECT_GT(by_bounds, 0) << "the bounds route was expected to settle some requests";
}

TEST(PathScale, AnytimeBoundsBracketTheOptimum) {
  // 7x7 from one top corner to the other: the relaxation proves 1080 degrees, the optimum is 1170.
  const Grid g = make_grid({0, 0, 700, 700}, 7, 7);
  PathOptions quick;
  quick.time_limit_s = 0.25;
  const PathResult any = min_turn_path(g, {0, 0}, {0, 6}, quick);
  const PathResult exact = min_turn_path(g, {0, 0}, {0, 6});
  EXPECT_TRUE(exact.optimal);
  EXPECT_EQ(optimality_text(exact), "optimal");
  EXPECT_NEAR(rad_to_deg(exact.total_turn_rad), 1170, 1e-9);
  EXPECT_EQ(check_path(g, any.nodes, {0, 0}, {0, 6}), "");
  EXPECT_NEAR(total_turn(g, any.nodes), any.total_turn_rad, 1e-9);
  EXPECT_LE(any.lower_bound_rad, exact.total_turn_rad + 1e-9);
  EXPECT_GE(any.total_turn_rad, exact.total_turn_rad - 1e-9);
  if (!any.optimal) {
    EXPECT_EQ(any.method, "beam+relaxation");
    EXPECT_LT(any.lower_bound_rad, any.total_turn_rad);
  }
}

TEST(PathScale, RelaxationBoundsBruteForceFromBelowOnSmallGrids) {
  // With a time limit too short for anything, the answer still carries a valid bound and path.
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const int rows = 3 + int(rng() % 2), cols = 3 + int(rng() % 2);
    const Grid g = make_grid({0, 0, 100.0 * cols, 100.0 * rows}, rows, cols);
    const Cell s = g.cell(int(rng() % std::size_t(g.size())));
    const auto best = test::brute_force_min_turn(g, s);
    for (int t = 0; t < g.size(); ++t) {
      if (g.cell(t) == s || std::isinf(best[std::size_t(t)])) continue;
      PathOptions o;
      o.time_limit_s = 1e-9;
      const PathResult p = min_turn_path(g, s, g.cell(t), o);
      EXPECT_LE(p.lower_bound_rad, best[std::size_t(t)] + 1e-9);
      EXPECT_GE(p.total_turn_rad, best[std::size_t(t)] - 1e-9);
      EXPECT_EQ(check_path(g, p.nodes, s, g.cell(t)), "");
      if (p.optimal) {
        EXPECT_NEAR(p.total_turn_rad, best[std::size_t(t)], 1e-9);
      } else {
        char text[80];
        std::snprintf(text, sizeof text, "best found; proven lower bound %.1f deg",
                      rad_to_deg(p.lower_bound_rad));
        EXPECT_EQ(optimality_text(p), text);
      }
    }
  }
}

TEST(PathScale, RelaxationIsThePathPlusCyclesOptimum) {
  // The bound is exactly the least turning of a path plus disjoint cycles, found by enumeration.
  // Without the exact search, the answer's bound is the relaxation's.
  int loose = 0;
  for (const auto& [rows, cols] : {std::pair{3, 3}, std::pair{3, 4}, std::pair{5, 2}}) {
    Grid g = make_grid({0, 0, 100.0 * cols, 70.0 * rows}, rows, cols);
    for (int s = 0; s < g.size(); ++s) {
      const auto paths = test::brute_force_min_turn(g, g.cell(s));
      for (int t = s + 1; t < g.size(); ++t) {
        const double truth = test::brute_force_path_plus_cycles(g, g.cell(s), g.cell(t));
        EXPECT_LE(truth, paths[std::size_t(t)] + 1e-9);
        PathOptions o;
        o.exact_search = false;
        if (std::isinf(truth)) {
          EXPECT_THROW(min_turn_path(g, g.cell(s), g.cell(t), o), InfeasibleError);
          continue;
        }
        if (std::isinf(paths[std::size_t(t)])) {  // cycles but no path: unproven without the search
          EXPECT_ANY_THROW(min_turn_path(g, g.cell(s), g.cell(t), o));
          continue;
        }
        const PathResult p = min_turn_path(g, g.cell(s), g.cell(t), o);
        EXPECT_NEAR(p.lower_bound_rad, truth, 1e-9) << rows << "x" << cols << " " << s << "->" << t;
        loose += paths[std::size_t(t)] > truth + 1e-9;
      }
    }
  }
  EXPECT_GT(loose, 0) << "some requests were expected to have cycles cheaper than any path";
}

TEST(PathScale, AnswersAreTheSameOnEveryRun) {
  // Two threads share the relaxation and the exact search; the answer must not depend on timing.
  const Grid g = make_grid({0, 0, 600, 600}, 6, 6);
  for (const auto& [s, t] : {std::pair{Cell{0, 0}, Cell{0, 5}}, std::pair{Cell{1, 0}, Cell{5, 0}}}) {
    const PathResult a = min_turn_path(g, s, t), b = min_turn_path(g, s, t);
    EXPECT_EQ(a.nodes, b.nodes);
    EXPECT_EQ(a.states, b.states);
    EXPECT_EQ(a.method, b.method);
  }
}

TEST(PathScale, NarrowSideNineIsTheLimit) {
  const Grid g = make_grid({0, 0, 1000, 1000}, 10, 10);
  try {
    min_turn_path(g, {0, 0}, {9, 9});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "grid");
  }
}

}  // namespace
}  // namespace serpentine
