// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The grid of nodes over the bounding area B (thesis section 3.1, Figures 3.6 and 3.8).

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "serpentine/core/geometry.h"

namespace serpentine {

/// A grid cell index: row (0 = top) and column (0 = left).
struct Cell {
  int row = 0, col = 0;
  bool operator==(const Cell& o) const { return row == o.row && col == o.col; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

/// The eight neighbour directions of the 8-connected grid, clockwise from east.
/// Indices: 0 E, 1 SE, 2 S, 3 SW, 4 W, 5 NW, 6 N, 7 NE.
constexpr std::array<Cell, 8> kDirections{
    {{0, 1}, {1, 1}, {1, 0}, {1, -1}, {0, -1}, {-1, -1}, {-1, 0}, {-1, 1}}};

/// rows × cols cells cut from the box B; a node sits at each cell centre. Nodes may be excluded
/// (irregular bounding areas). Node ids are row-major: `id = row * cols + col`.
struct Grid {
  int rows = 0, cols = 0;
  Box2 box;                    ///< B, pixels
  std::vector<Vec2> position;  ///< #rows*cols node positions, pixels (cell centres)
  std::vector<char> excluded;  ///< #rows*cols, nonzero = excluded from the path

  int size() const { return rows * cols; }
  int id(Cell c) const { return c.row * cols + c.col; }
  Cell cell(int id) const { return {id / cols, id % cols}; }
  bool inside(Cell c) const { return c.row >= 0 && c.row < rows && c.col >= 0 && c.col < cols; }
  bool is_excluded(Cell c) const { return excluded[std::size_t(id(c))] != 0; }
  /// Number of nodes that are not excluded.
  int included_count() const;
};

/// Builds the grid: `rows` × `cols` cells over `box`, nodes at the cell centres.
/// @throw InputError (field `grid`) unless rows, cols >= 1 and the box has positive size.
Grid make_grid(const Box2& box, int rows, int cols);

/// Marks `cells` excluded. @throw InputError (field `exclude`) for a cell outside the grid.
void exclude_cells(Grid& grid, const std::vector<Cell>& cells);

/// "row,col", as the command line and error messages write a cell.
std::string cell_text(Cell c);

/// The node nearest to pixel `p` (ties go to the lower id), excluded nodes included.
Cell nearest_node(const Grid& grid, const Vec2& p);

/// Number of 8-connected components of the non-excluded nodes.
int count_components(const Grid& grid);

}  // namespace serpentine
