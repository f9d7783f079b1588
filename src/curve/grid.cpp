// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/curve/grid.h"

#include <string>

#include "serpentine/core/error.h"

namespace serpentine {

int Grid::included_count() const {
  int n = 0;
  for (char e : excluded) n += e ? 0 : 1;
  return n;
}

Grid make_grid(const Box2& box, int rows, int cols) {
  if (rows < 1 || cols < 1)
    throw InputError(
        "", "grid",
        "rows and columns must be at least 1, got " + std::to_string(rows) + "x" + std::to_string(cols));
  if (!(box.x1 > box.x0) || !(box.y1 > box.y0)) throw InputError("", "box", "x0 < x1 and y0 < y1 expected");
  Grid g;
  g.rows = rows;
  g.cols = cols;
  g.box = box;
  g.excluded.assign(std::size_t(rows * cols), 0);
  g.position.reserve(std::size_t(rows * cols));
  const double cw = box.width() / cols, ch = box.height() / rows;
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) g.position.emplace_back(box.x0 + (c + 0.5) * cw, box.y0 + (r + 0.5) * ch);
  return g;
}

void exclude_cells(Grid& grid, const std::vector<Cell>& cells) {
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (!grid.inside(cells[i]))
      throw InputError("", "exclude[" + std::to_string(i) + "]",
                       "a cell inside the " + std::to_string(grid.rows) + "x" + std::to_string(grid.cols) +
                           " grid expected, got " + std::to_string(cells[i].row) + "," +
                           std::to_string(cells[i].col));
    grid.excluded[std::size_t(grid.id(cells[i]))] = 1;
  }
}

std::string cell_text(Cell c) { return std::to_string(c.row) + "," + std::to_string(c.col); }

Cell nearest_node(const Grid& grid, const Vec2& p) {
  int best = 0;
  double best_d = (grid.position[0] - p).squaredNorm();
  for (int i = 1; i < grid.size(); ++i) {
    const double d = (grid.position[std::size_t(i)] - p).squaredNorm();
    if (d < best_d) best_d = d, best = i;
  }
  return grid.cell(best);
}

int count_components(const Grid& grid) {
  std::vector<int> seen(std::size_t(grid.size()), 0);
  int components = 0;
  std::vector<int> stack;
  for (int start = 0; start < grid.size(); ++start) {
    if (grid.excluded[std::size_t(start)] || seen[std::size_t(start)]) continue;
    ++components;
    seen[std::size_t(start)] = 1;
    stack.push_back(start);
    while (!stack.empty()) {
      const Cell c = grid.cell(stack.back());
      stack.pop_back();
      for (const Cell& d : kDirections) {
        const Cell n{c.row + d.row, c.col + d.col};
        if (!grid.inside(n) || grid.is_excluded(n) || seen[std::size_t(grid.id(n))]) continue;
        seen[std::size_t(grid.id(n))] = 1;
        stack.push_back(grid.id(n));
      }
    }
  }
  return components;
}

}  // namespace serpentine
