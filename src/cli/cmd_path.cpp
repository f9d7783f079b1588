// SPDX-License-Identifier: GPL-3.0-or-later
// serpentine path: the minimum-turn Hamiltonian path alone.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "command.h"
#include "serpentine/core/error.h"
#include "serpentine/core/progress.h"
#include "serpentine/curve/path.h"

namespace serpentine::cli {
namespace {

struct PathOptionsCli {
  std::string grid, start, end, box;
  std::vector<std::string> exclude;
  bool json = false;
  double time_limit = 60;
};

/// The path drawn as the grid with each node's position in the order ('x' for excluded nodes).
std::string draw_order(const Grid& g, const std::vector<Cell>& nodes) {
  std::vector<std::string> label(std::size_t(g.size()), "x");
  for (std::size_t i = 0; i < nodes.size(); ++i) label[std::size_t(g.id(nodes[i]))] = std::to_string(i);
  std::string out;
  for (int r = 0; r < g.rows; ++r) {
    for (int c = 0; c < g.cols; ++c) out += fmt::format("{:>4}", label[std::size_t(g.id({r, c}))]);
    out += "\n";
  }
  return out;
}

void run_path(const PathOptionsCli& o) {
  const auto [rows, cols] = parse_grid_size(o.grid, "--grid");
  if (double(rows) * cols > 65536)  // the narrow side is at most 9: 9 x 7281 is already far past any use
    throw InputError("command line", "--grid",
                     fmt::format("at most 65536 nodes expected, got {}x{}", rows, cols));
  const Box2 box = o.box.empty() ? Box2{0, 0, 100.0 * cols, 100.0 * rows} : parse_box(o.box, "--box");
  Grid grid = make_grid(box, rows, cols);
  std::vector<Cell> excluded;
  for (const auto& e : o.exclude) excluded.push_back(parse_cell(e, "--exclude"));
  PathResult p;
  try {
    exclude_cells(grid, excluded);
    Progress progress("path", path_progress_steps(grid.size()));
    PathOptions options;
    options.time_limit_s = o.time_limit;
    p = min_turn_path(grid, parse_cell(o.start, "--start"), parse_cell(o.end, "--end"), options, &progress);
  } catch (const InfeasibleError& e) {
    throw InfeasibleError("command line",
                          "--" + (e.field().rfind("exclude", 0) == 0 ? std::string("exclude") : e.field()),
                          e.expected());
  } catch (const InputError& e) {
    if (e.source() == "command line") throw;
    throw InputError("command line",
                     "--" + (e.field().rfind("exclude", 0) == 0 ? std::string("exclude") : e.field()),
                     e.expected());
  }
  const double turn_deg = rad_to_deg(p.total_turn_rad);
  if (o.json) {
    nlohmann::json nodes = nlohmann::json::array();
    for (const Cell& c : p.nodes) nodes.push_back({c.row, c.col});
    const nlohmann::json out{{"nodes", nodes},       {"total_turn_deg", turn_deg},
                             {"optimal", p.optimal}, {"lower_bound_deg", rad_to_deg(p.lower_bound_rad)},
                             {"method", p.method},   {"states", p.states}};
    std::cout << out.dump() << "\n";
    return;
  }
  const std::string proof =
      p.optimal ? "optimal, by " + p.method
                : fmt::format("not proven optimal: lower bound {:.3f} deg", rad_to_deg(p.lower_bound_rad));
  std::cout << fmt::format("{}x{} grid, {} nodes, total turn {:.3f} deg ({}), {} states\n", rows, cols,
                           p.nodes.size(), turn_deg, proof, p.states)
            << draw_order(grid, p.nodes);
}

}  // namespace

CommandSpec path_command() {
  return {
      "path", "the minimum-turn Hamiltonian path through a grid, alone", [](CLI::App& sub) {
        auto o = std::make_shared<PathOptionsCli>();
        sub.footer(
            "Finds the Hamiltonian path from --start to --end through every non-excluded node of an "
            "8-connected "
            "grid with the least total turning angle, never using both diagonals of one square (thesis "
            "section "
            "3.2), by a frontier dynamic program over the grid's narrower side (at most 9 nodes). A "
            "relaxation "
            "of the same program (path plus cycles) bounds the optimum from below and a beam search finds a "
            "path; when they meet the path is proven optimal, otherwise the full exact search decides. Past "
            "--time-limit (default 60 s) or 80% of the free memory it answers with the best path found and "
            "the "
            "proven lower bound. Rows and columns "
            "count from 0 at the top left. Prints the node order as a grid, or with --json one object "
            "{\"nodes\": [[r,c],...], \"total_turn_deg\": X, \"optimal\": true, \"lower_bound_deg\": L, "
            "\"method\": M, \"states\": N}. An infeasible request exits with code 2 and says why.");
        sub.add_option("--grid", o->grid, "grid size ROWSxCOLS, e.g. 3x4")->required()->type_name("RxC");
        sub.add_option("--start", o->start, "start node ROW,COL")->required()->type_name("R,C");
        sub.add_option("--end", o->end, "end node ROW,COL")->required()->type_name("R,C");
        sub.add_option("--exclude", o->exclude, "a node ROW,COL left out of the path")->type_name("R,C");
        sub.add_option("--box", o->box,
                       "bounding area X0,Y0,X1,Y1 in pixels; turning angles use the real node positions of "
                       "non-square cells (default: 100-pixel square cells)")
            ->type_name("X0,Y0,X1,Y1");
        sub.add_option("--time-limit", o->time_limit,
                       "seconds the search may take; past it, the best path found and a proven lower bound "
                       "(0: no limit)")
            ->check(number_in(0.0, 1e6))
            ->type_name("SECONDS");
        sub.add_flag("--json", o->json, "print one JSON object instead of the drawing");
        return [o] { run_path(*o); };
      }};
}

}  // namespace serpentine::cli
