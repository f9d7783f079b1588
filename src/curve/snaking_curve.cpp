// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/curve/snaking_curve.h"

#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>

#include "serpentine/core/error.h"

namespace serpentine {
namespace {

std::size_t path_index(const std::vector<Cell>& nodes, Cell c) {
  for (std::size_t i = 0; i < nodes.size(); ++i)
    if (nodes[i] == c) return i;
  return nodes.size();
}

/// Moved pixel positions of the path nodes.
std::vector<Vec2> moved_pixels(const Grid& grid, const std::vector<Cell>& nodes,
                               const std::vector<NodeMove>& moves) {
  std::vector<Vec2> px;
  for (const Cell& c : nodes) px.push_back(grid.position[std::size_t(grid.id(c))]);
  for (std::size_t k = 0; k < moves.size(); ++k) {
    const std::size_t i = path_index(nodes, moves[k].node);
    if (i == nodes.size())
      throw InputError("", "move[" + std::to_string(k) + "].node",
                       "a node on the path expected, got " + cell_text(moves[k].node));
    px[i] = moves[k].to;
  }
  return px;
}

/// Control points (nodes plus injected tangent points), their weights and node indices.
void make_control_points(const CurveParams& p, SnakingCurve& sc) {
  const auto& nodes = sc.path.nodes;
  std::vector<double> w(nodes.size(), 1.0);
  for (std::size_t i = 1; i + 1 < nodes.size(); ++i)
    if (turns_135(nodes, i)) w[i] = p.turn_weight_135;
  for (std::size_t k = 0; k < p.weights.size(); ++k) {
    const std::size_t i = path_index(nodes, p.weights[k].node);
    if (i == nodes.size())
      throw InputError("", "weights[" + std::to_string(k) + "].node",
                       "a node on the path expected, got " + cell_text(p.weights[k].node));
    w[i] = p.weights[k].weight;
  }
  auto& cp = sc.nurbs.control_points;
  auto& cw = sc.nurbs.weights;
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    cp.push_back(sc.node_points[i]);
    cw.push_back(w[i]);
    sc.control_node.push_back(int(i));
  }
  // Forced tangents: a control point injected a third of the first (last) leg away along the tangent.
  if (p.start_tangent && cp.size() >= 2) {
    const double leg = (cp[1] - cp[0]).norm() / 3;
    cp.insert(cp.begin() + 1, cp[0] + leg * p.start_tangent->normalized());
    cw.insert(cw.begin() + 1, 1.0);
    sc.control_node.insert(sc.control_node.begin() + 1, -1);
  }
  if (p.end_tangent && cp.size() >= 2) {
    const std::size_t n = cp.size();
    const double leg = (cp[n - 1] - cp[n - 2]).norm() / 3;
    cp.insert(cp.end() - 1, cp[n - 1] - leg * p.end_tangent->normalized());
    cw.insert(cw.end() - 1, 1.0);
    sc.control_node.insert(sc.control_node.end() - 1, -1);
  }
}

void check_params(const CurveParams& p) {
  if (p.degree < 1 || p.degree > 5) throw InputError("", "degree", "an integer from 1 to 5 expected");
  if (!(p.turn_weight_135 > 0)) throw InputError("", "turn_weight_135", "a weight > 0 expected");
  if (!(p.depth_offset > 0))
    throw InputError("", "depth.offset",
                     "a distance > 0 expected (the curve must stay in front of the camera)");
  for (std::size_t k = 0; k < p.weights.size(); ++k)
    if (!(p.weights[k].weight > 0))
      throw InputError("", "weights[" + std::to_string(k) + "].weight", "a weight > 0 expected");
  for (const auto* t : {&p.start_tangent, &p.end_tangent})
    if (*t && !((**t).norm() > 0))
      throw InputError("", t == &p.start_tangent ? "start_tangent" : "end_tangent",
                       "a non-zero direction or null expected");
}

}  // namespace

bool turns_135(const std::vector<Cell>& nodes, std::size_t i) {
  const Vec2 a(nodes[i].col - nodes[i - 1].col, nodes[i].row - nodes[i - 1].row);
  const Vec2 b(nodes[i + 1].col - nodes[i].col, nodes[i + 1].row - nodes[i].row);
  const double turn = std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0));
  return std::abs(turn - deg_to_rad(135)) < 1e-6;
}

PathResult solve_curve_path(const CurveParams& p, Progress* progress) {
  check_params(p);
  Grid grid = make_grid(p.box, p.rows, p.cols);
  exclude_cells(grid, p.exclude);
  try {
    PathOptions options;
    options.time_limit_s = p.time_limit_s;
    return min_turn_path(grid, nearest_node(grid, p.start_px), nearest_node(grid, p.end_px), options,
                         progress);
  } catch (const InfeasibleError& e) {
    throw InfeasibleError("", e.field(), e.expected());
  }
}

SnakingCurve build_snaking_curve(const CurveParams& p, const Camera& camera, const ImageSize& image,
                                 const std::vector<double>& section_lengths, Progress* progress) {
  return build_snaking_curve(p, camera, image, section_lengths, solve_curve_path(p, progress));
}

SnakingCurve build_snaking_curve(const CurveParams& p, const Camera& camera, const ImageSize& image,
                                 const std::vector<double>& section_lengths, const PathResult& path) {
  check_params(p);
  SnakingCurve sc;
  // Step 1: grid, exclusions, start and end nodes; the path, which must be the grid's.
  sc.grid = make_grid(p.box, p.rows, p.cols);
  exclude_cells(sc.grid, p.exclude);
  sc.start = nearest_node(sc.grid, p.start_px);
  sc.end = nearest_node(sc.grid, p.end_px);
  if (path.nodes.empty() || !(path.nodes.front() == sc.start) || !(path.nodes.back() == sc.end))
    throw std::invalid_argument("build_snaking_curve: the path does not join the grid's start and end");
  sc.path = path;
  // Step 2: move nodes in 2D, assign depths, lift to 3D.
  sc.pixels = moved_pixels(sc.grid, sc.path.nodes, p.moves);
  sc.depths = depth_spacing(int(sc.pixels.size()), p.spacing, p.depth_change);
  for (std::size_t i = 0; i < sc.pixels.size(); ++i)
    sc.node_points.push_back(lift_to_depth(camera, image, sc.pixels[i], sc.depths[i], p.depth_offset));
  if (p.start_point) sc.node_points.front() = *p.start_point;
  // Step 3: the NURBS curve.
  make_control_points(p, sc);
  const int n_ctrl = int(sc.nurbs.control_points.size());
  if (n_ctrl < 2) throw InputError("", "grid", "a path of at least two nodes expected");
  sc.nurbs.degree = std::min(p.degree, n_ctrl - 1);
  sc.nurbs.knots = clamped_uniform_knots(n_ctrl, sc.nurbs.degree);
  sc.nurbs.validate();
  // Step 4: sections by arc-length fractions.
  const std::vector<double> lengths = section_lengths.empty() ? std::vector<double>{1.0} : section_lengths;
  const double sum = std::accumulate(lengths.begin(), lengths.end(), 0.0);
  for (std::size_t k = 0; k < lengths.size(); ++k)
    if (!(lengths[k] > 0))
      throw InputError("", "sections[" + std::to_string(k) + "].length", "a length > 0 expected");
  double at = 0;
  for (double len : lengths) {
    sc.sections.push_back({at / sum, (at + len) / sum});
    at += len;
  }
  if (!sc.sections.empty()) sc.sections.back().end = 1.0;
  return sc;
}

}  // namespace serpentine
