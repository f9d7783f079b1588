// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/curve/snaking_curve.h"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <optional>
#include <stdexcept>
#include <string>

#include "serpentine/core/error.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/clearance.h"
#include "serpentine/curve/metrics.h"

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

/// The control-point weight of every path node: 1, turn_weight_135 where the path turns by 135°, or
/// the scene's override.
std::vector<double> node_weights(const CurveParams& p, const std::vector<Cell>& nodes) {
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
  return w;
}

// Caps that face the eye (docs/curve.md, "Caps that face the eye"). A section's end is turned toward
// the eye by a straight stretch of control points C - a·t, C, C + a·t through a point C above a leg
// of the path: at the middle one's Greville parameter only those three basis functions are non-zero
// and the curve passes through C heading exactly along t. The curve's end takes t as its end tangent.
constexpr double kMinLegFraction = 0.02;  ///< a turn's centre keeps this far (in pixels, per leg) from nodes
constexpr double kMinDepthShare = 0.25;   ///< the spacing rule keeps at least this share of D_change
constexpr double kRoom = 2;               ///< depth kept free on either side of a turn, per unit half-length
constexpr double kBendMargin = 1.1;       ///< a turn's radius of curvature must exceed this times the cap's
constexpr double kBendWindow = 1.6;       ///< a turn's bends lie within this many half-lengths of its centre

/// A section end turned toward the eye.
struct Turn {
  std::size_t section = 0;
  double tau = 0;           ///< where above the path: leg floor(tau), at pixel fraction tau - leg
  double half = 0;          ///< the straight stretch's half-length a, world units
  double angle = 0;         ///< between its direction t and the direction to the eye, radians
  bool at_end = false;      ///< the curve's end, turned by its end tangent
  std::size_t control = 0;  ///< once assembled: the index of its centre control point
  Vec3 direction = Vec3::Zero();
  std::size_t leg() const { return std::size_t(tau); }
  /// The depth it takes: kRoom·a on either side of its centre (the end: before it).
  double room() const { return (at_end ? 1 : 2) * kRoom * half; }
  double fraction() const { return tau - std::floor(tau); }
};

/// The depth the turns take.
double need_for(const std::vector<Turn>& turns) {
  double need = 0;
  for (const Turn& t : turns) need += t.room();
  return need;
}

/// The nodes' depths with room for the turns: each takes kRoom·a on either side of its centre (the
/// end: before it) out of the spacing rule's steps, which shrink in proportion; the first and the last
/// depth stay. `share` receives the share of the steps that is left to the spacing rule.
std::vector<double> depths_with_room(const std::vector<double>& d, const std::vector<Turn>& turns,
                                     double& share) {
  std::vector<double> room(d.size() - 1, 0.0), out(d.size());
  for (const Turn& t : turns) room[t.leg()] += t.room();
  share = 1 - need_for(turns) / (d.front() - d.back());
  out[0] = d[0];
  for (std::size_t i = 0; i + 1 < d.size(); ++i) out[i + 1] = out[i] - (share * (d[i] - d[i + 1]) + room[i]);
  out.back() = d.back();
  return out;
}

/// Pixel fraction of `p`'s projection along the segment a → b.
double along(const Camera& camera, const ImageSize& image, const Vec3& p, const Vec2& a, const Vec2& b) {
  return (camera.project(p, image) - a).dot(b - a) / std::max((b - a).squaredNorm(), 1e-300);
}

/// Unit direction at `at`, `angle` from the direction to the eye toward the image direction of leg
/// a → b (the plane of the eye and the leg, so the projection stays on the leg's line).
Vec3 toward_eye(const Vec3& at, const Vec3& eye, const Vec3& a, const Vec3& b, double angle) {
  const Vec3 e = (eye - at).normalized();
  Vec3 w = (b - a) - (b - a).dot(e) * e;
  w = w.norm() > 0 ? w.normalized() : Vec3::Zero();
  return (std::cos(angle) * e + std::sin(angle) * w).normalized();
}

/// Sets the turn's direction with `aim` (which says whether its stretch stays within its stretch of
/// the leg in the image) and halves its angle until it does: after 8 halvings, straight at the eye.
template <class Aim>
void lean(Turn& t, Aim aim) {
  for (int tries = 0;; ++tries) {
    if (aim() || tries == 8) return;
    t.angle *= 0.5;
    if (tries == 7) t.angle = 0;
  }
}

/// Lifts the nodes to `depths`, lays the control points out (nodes, turns, injected tangents) and
/// makes the NURBS curve. Turns whose stretch would leave its stretch of the leg in the image are
/// leaned closer to the direction to the eye.
void assemble(const CurveParams& p, const Camera& camera, const ImageSize& image,
              const std::vector<double>& base, double share, std::vector<Turn>& turns, SnakingCurve& sc) {
  const std::vector<double>& d = sc.depths;
  const std::size_t n = sc.pixels.size();
  sc.node_points.clear();
  for (std::size_t i = 0; i < n; ++i)
    sc.node_points.push_back(lift_to_depth(camera, image, sc.pixels[i], d[i], p.depth_offset));
  if (p.start_point) sc.node_points.front() = *p.start_point;
  const std::vector<double> w = node_weights(p, sc.path.nodes);
  auto& cp = sc.nurbs.control_points;
  auto& cw = sc.nurbs.weights;
  cp.clear(), cw.clear(), sc.control_node.clear();
  std::optional<std::size_t> end_turn;
  for (std::size_t i = 0; i < n; ++i) {
    cp.push_back(sc.node_points[i]), cw.push_back(w[i]), sc.control_node.push_back(int(i));
    if (i + 1 == n) break;
    const Vec2 &a = sc.pixels[i], &b = sc.pixels[i + 1];
    double room_used = 0, lo = 0;  // the depth taken by earlier turns on this leg; the last one's fraction
    for (std::size_t k = 0; k < turns.size(); ++k) {
      Turn& t = turns[k];
      if (t.leg() != i) continue;
      if (t.at_end) {
        end_turn = k;
        continue;
      }
      const double f = t.fraction();
      const double hi = k + 1 < turns.size() && turns[k + 1].leg() == i && !turns[k + 1].at_end
                            ? turns[k + 1].fraction()
                            : 1.0;
      const double depth = d[i] - share * (base[i] - base[i + 1]) * f - room_used - kRoom * t.half;
      room_used += 2 * kRoom * t.half;
      const Vec3 c = lift_to_depth(camera, image, a + f * (b - a), depth, p.depth_offset);
      lean(t, [&] {
        t.direction = toward_eye(c, camera.position, sc.node_points[i], sc.node_points[i + 1], t.angle);
        const double before = along(camera, image, c - t.half * t.direction, a, b);
        const double after = along(camera, image, c + t.half * t.direction, a, b);
        return before >= lo + 0.5 * (f - lo) && after <= f + 0.5 * (hi - f);
      });
      lo = f;
      cp.push_back(c - t.half * t.direction), cw.push_back(1), sc.control_node.push_back(-1);
      t.control = cp.size();
      cp.push_back(c), cw.push_back(1), sc.control_node.push_back(-1);
      cp.push_back(c + t.half * t.direction), cw.push_back(1), sc.control_node.push_back(-1);
    }
  }
  // Tangents: forced by the scene, or the end turned toward the eye; a control point injected along
  // the tangent next to the end point makes the end derivative point exactly that way.
  bool forced_end = p.end_tangent.has_value();
  Vec3 end_tangent = forced_end ? p.end_tangent->normalized() : Vec3::Zero();
  double end_leg = 0;
  if (cp.size() >= 2) end_leg = (cp[cp.size() - 1] - cp[cp.size() - 2]).norm() / 3;
  if (end_turn && n >= 2) {
    Turn& t = turns[*end_turn];
    const Vec2 &a = sc.pixels[n - 2], &b = sc.pixels[n - 1];
    double lo = 0;
    for (const Turn& o : turns)
      if (!o.at_end && o.leg() == n - 2) lo = o.fraction();
    lean(t, [&] {
      t.direction = toward_eye(cp.back(), camera.position, sc.node_points[n - 2], cp.back(), t.angle);
      return along(camera, image, cp.back() - t.half * t.direction, a, b) >= lo + 0.5 * (1 - lo);
    });
    forced_end = true, end_tangent = t.direction, end_leg = t.half;
  }
  if (forced_end && cp.size() >= 2) {
    cp.insert(cp.end() - 1, cp.back() - end_leg * end_tangent);
    cw.insert(cw.end() - 1, 1.0);
    sc.control_node.insert(sc.control_node.end() - 1, -1);
  }
  if (p.start_tangent && cp.size() >= 2) {
    const double leg = (cp[1] - cp[0]).norm() / 3;
    cp.insert(cp.begin() + 1, cp[0] + leg * p.start_tangent->normalized());
    cw.insert(cw.begin() + 1, 1.0);
    sc.control_node.insert(sc.control_node.begin() + 1, -1);
    for (Turn& t : turns) ++t.control;
  }
  const int n_ctrl = int(cp.size());
  if (n_ctrl < 2) throw InputError("", "grid", "a path of at least two nodes expected");
  sc.nurbs.degree = std::min(p.degree, n_ctrl - 1);
  sc.nurbs.knots = clamped_uniform_knots(n_ctrl, sc.nurbs.degree);
  sc.nurbs.validate();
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
  if (!(p.cap_facing_deg > 0 && p.cap_facing_deg <= 90))
    throw InputError("", "cap_facing_deg", "an angle in (0, 90] degrees expected");
  for (double r : p.cap_radius)
    if (!(r >= 0)) throw InputError("", "cap_radius", "radii >= 0 expected");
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

namespace {

/// The Greville parameter of control point `m`: where a straight triple centred on it is passed.
double greville(const NurbsCurve& c, std::size_t m) {
  double u = 0;
  for (int j = 1; j <= c.degree; ++j) u += c.knots[m + std::size_t(j)];
  return c.degree > 0 ? u / c.degree : c.knots[m];
}

/// The arc length of the turn's centre (the end's: the whole curve's).
double centre_s(const SnakingCurve& sc, const ArcLength& arc, const Turn& t) {
  return t.at_end ? arc.total() : arc.length_at(greville(sc.nurbs, t.control));
}

/// The sections' end fractions: the turns' centres, the requested ends elsewhere.
void place_sections(const std::vector<double>& ends, const std::vector<Turn>& turns, SnakingCurve& sc) {
  const ArcLength arc(sc.nurbs);
  std::vector<double> at = ends;
  for (const Turn& t : turns)
    if (!t.at_end) at[t.section] = centre_s(sc, arc, t) / arc.total();
  sc.sections.clear();
  double from = 0;
  for (std::size_t k = 0; k < at.size(); ++k) {
    const double to = k + 1 == at.size() ? 1.0 : std::clamp(at[k], from + 1e-6, 1.0);
    sc.sections.push_back({from, to});
    from = to;
  }
}

/// The polygon positions (node index, fractional between nodes) at the nodes' and the turns'
/// centres' Greville points, by arc-length fraction: built once a round, not once a turn (with 32
/// sections the per-turn arc-length tables made a tube take 39 s).
std::vector<std::pair<double, double>> known_positions(const SnakingCurve& sc,
                                                       const std::vector<Turn>& turns) {
  const ArcLength arc(sc.nurbs);
  std::vector<std::pair<double, double>> known;  // (fraction, position)
  for (std::size_t m = 0; m < sc.control_node.size(); ++m)
    if (sc.control_node[m] >= 0)
      known.push_back({arc.length_at(greville(sc.nurbs, m)) / arc.total(), double(sc.control_node[m])});
  for (const Turn& t : turns)
    if (!t.at_end) known.push_back({centre_s(sc, arc, t) / arc.total(), t.tau});
  std::sort(known.begin(), known.end());
  return known;
}

/// The polygon position whose curve point lies at arc-length fraction `f`, interpolated in `known`.
double position_at(const std::vector<std::pair<double, double>>& known, double f) {
  if (f <= known.front().first) return known.front().second;
  for (std::size_t i = 1; i < known.size(); ++i)
    if (f <= known[i].first) {
      const auto [f0, p0] = known[i - 1];
      const auto [f1, p1] = known[i];
      return f1 > f0 ? p0 + (p1 - p0) * (f - f0) / (f1 - f0) : p1;
    }
  return known.back().second;
}

/// Keeps the turns' centres inside their legs, in order and apart, from leg `first` on (1 when the
/// curve's start is placed by the scene, not lifted from its pixel: the first leg is not the path's).
void keep_on_legs(std::vector<Turn>& turns, std::size_t nodes, std::size_t first) {
  double previous = double(first) - kMinLegFraction;
  for (Turn& t : turns) {
    if (t.at_end) {
      t.tau = double(nodes) - 2 + 1 - 1e-9;  // the last leg
      continue;
    }
    double tau = std::max(t.tau, previous + kMinLegFraction);
    std::size_t leg = std::min(std::size_t(std::max(0.0, tau)), nodes - 2);
    double f = std::clamp(tau - double(leg), kMinLegFraction, 1 - kMinLegFraction);
    if (double(leg) + f < previous + kMinLegFraction - 1e-12 && leg + 2 < nodes) ++leg, f = kMinLegFraction;
    t.tau = double(leg) + f;
    previous = t.tau;
  }
}

/// The radius of curvature from a curve's point, first and second derivatives (infinite where it
/// runs straight).
double radius_of_curvature(const NurbsCurve::Derivatives& d) {
  const double speed = d[1].norm(), cross = d[1].cross(d[2]).norm();
  return cross > 0 ? speed * speed * speed / cross : std::numeric_limits<double>::infinity();
}

/// The smallest radius of curvature of `c` between arc lengths a and b.
double bend_radius(const NurbsCurve& c, const ArcLength& arc, double a, double b) {
  double r = std::numeric_limits<double>::infinity();
  a = std::max(a, 0.0), b = std::min(b, arc.total());
  for (int i = 0; i <= 200; ++i)
    r = std::min(r, radius_of_curvature(c.derivatives(arc.param_at(a + (b - a) * i / 200), 2)));
  return r;
}

/// The largest distance, as a fraction of the curve, between a turn's centre and its section end.
double worst_shift(const SnakingCurve& sc, const std::vector<Turn>& turns, const std::vector<double>& ends) {
  const ArcLength arc(sc.nurbs);
  double worst = 0;
  for (const Turn& t : turns)
    if (!t.at_end) worst = std::max(worst, std::abs(centre_s(sc, arc, t) / arc.total() - ends[t.section]));
  return worst;
}

/// Lays the curve out with `turns` and moves their centres along the path until each is at its
/// section's end (a secant step on the polygon position against arc length); returns the worst shift.
double place_turns(const CurveParams& p, const Camera& camera, const ImageSize& image,
                   const std::vector<double>& base, const std::vector<double>& ends, std::vector<Turn>& turns,
                   double& share, SnakingCurve& sc) {
  const double angle = turns.front().angle;
  double worst = 1;
  for (int step = 0; step < 12; ++step) {
    for (Turn& t : turns) t.angle = angle;
    sc.depths = depths_with_room(base, turns, share);
    assemble(p, camera, image, base, share, turns, sc);
    worst = worst_shift(sc, turns, ends);
    if (worst < 1e-3) break;
    std::vector<double> wanted;
    const auto known = known_positions(sc, turns);
    for (const Turn& t : turns)
      if (!t.at_end) wanted.push_back(position_at(known, ends[t.section]));
    std::size_t j = 0;
    for (Turn& t : turns)
      if (!t.at_end) t.tau = wanted[j++];
    keep_on_legs(turns, sc.pixels.size(), p.start_point ? 1 : 0);
  }
  return worst;
}

/// place_turns, then for a turn held at a node's side short of its section end, the node's other
/// side: crossing a node, a turn's straight stretch goes from before the node's depth to after it, so
/// the end it reaches jumps; whichever side ends nearer is kept.
void settle_turns(const CurveParams& p, const Camera& camera, const ImageSize& image,
                  const std::vector<double>& base, const std::vector<double>& ends, std::vector<Turn>& turns,
                  double& share, SnakingCurve& sc) {
  double worst = place_turns(p, camera, image, base, ends, turns, share, sc);
  for (std::size_t k = 0; k < turns.size() && worst >= 1e-3; ++k) {
    Turn& t = turns[k];
    const double f = t.fraction();
    if (t.at_end || (f > 1.5 * kMinLegFraction && f < 1 - 1.5 * kMinLegFraction)) continue;
    std::vector<Turn> other = turns;
    const double node = f < 0.5 ? std::floor(t.tau) : std::floor(t.tau) + 1;
    other[k].tau = f < 0.5 ? node - 2 * kMinLegFraction : node + 2 * kMinLegFraction;
    if (other[k].tau <= (p.start_point ? 1.0 : 0.0) || other[k].tau >= double(sc.pixels.size()) - 1) continue;
    keep_on_legs(other, sc.pixels.size(), p.start_point ? 1 : 0);
    SnakingCurve trial = sc;
    double trial_share = share;
    // Started on the node's far side, everything settles again.
    const double w = place_turns(p, camera, image, base, ends, other, trial_share, trial);
    if (w < worst) turns = other, sc = std::move(trial), share = trial_share, worst = w;
  }
  if (worst >= 1e-3) {  // the last layout tried may not be the one kept
    sc.depths = depths_with_room(base, turns, share);
    assemble(p, camera, image, base, share, turns, sc);
  }
}

/// The clearance along the curve of tubes of the sections' radii, flaring into their caps over the
/// last max(2·r, 2.5·(cap − r)) of each section (at most 45% of it), as the tubes do (docs/tubes.md).
Clearance section_clearance(const CurveParams& p, const SnakingCurve& sc) {
  const ArcLength arc(sc.nurbs);
  const double length = arc.total();
  auto radius_at = [&](std::size_t k, double s) {
    const double r = k < p.section_radius.size() ? p.section_radius[k] : 0.0;
    const double cap = std::max(r, k < p.cap_radius.size() ? p.cap_radius[k] : 0.0);
    const double s0 = sc.sections[k].start * length, s1 = sc.sections[k].end * length;
    const double flare = std::min(std::max(2 * r, 2.5 * (cap - r)), 0.45 * (s1 - s0));
    const double x = flare > 0 ? std::clamp((s - (s1 - flare)) / flare, 0.0, 1.0) : 0.0;
    return r + (cap - r) * x * x * (3 - 2 * x);
  };
  std::vector<ClearanceSample> x;
  const int n = 800;
  std::size_t k = 0;
  for (int i = 0; i <= n; ++i) {
    const double f = double(i) / n;
    while (k + 1 < sc.sections.size() && f > sc.sections[k].end) ++k;
    const auto d = sc.nurbs.derivatives(arc.param_at(f * length), 2);
    ClearanceSample c;
    c.s = f * length;
    c.point = d[0];
    c.radius = radius_at(k, c.s);
    c.radius_of_curvature = radius_of_curvature(d);
    x.push_back(c);
  }
  return measure_clearance(x);
}

/// Turns every section's end toward the eye (docs/curve.md, "Caps that face the eye"): a straight
/// stretch at each, the nodes' depths making room for it, its place along the leg found so that the
/// section keeps its length, and its half-length grown until its bends are gentler than the cap.
void turn_caps(const CurveParams& p, const Camera& camera, const ImageSize& image,
               const std::vector<double>& ends, SnakingCurve& sc) {
  const std::size_t n = sc.pixels.size();
  const std::vector<double> base = sc.depths;
  const double length = ArcLength(sc.nurbs).total();
  const double angle = deg_to_rad(0.5 * std::min(p.cap_facing_deg, 2 * kCapFaceLimitDeg));
  auto radius = [&](const Turn& t) {
    return t.section < p.cap_radius.size() ? p.cap_radius[t.section] : 0.0;
  };
  auto half0 = [&](const Turn& t) { return std::max(2 * radius(t), 0.15 * length / double(n - 1)); };
  std::vector<Turn> turns;
  const auto nodes_only = known_positions(sc, {});
  for (std::size_t k = 0; k < ends.size(); ++k) {
    if (k + 1 == ends.size() && p.end_tangent) continue;  // the scene's end tangent wins
    Turn t;
    t.section = k, t.angle = angle, t.at_end = k + 1 == ends.size();
    if (!t.at_end) t.tau = position_at(nodes_only, ends[k]);
    turns.push_back(t);
  }
  const double total = base.front() - base.back();
  double share = 1;
  const bool radii_known =
      std::any_of(p.section_radius.begin(), p.section_radius.end(), [](double r) { return r > 0; });
  // The thesis's curve, its sections placed, as it came.
  const Clearance before = radii_known ? section_clearance(p, sc) : Clearance{};
  for (;;) {
    // A turn that would bend tighter than the cap is thick, for want of depth, is not made: the
    // tightest is given up and the others are laid out again with its depth.
    while (!turns.empty()) {
      for (Turn& t : turns) t.half = half0(t);
      keep_on_legs(turns, n, p.start_point ? 1 : 0);
      bool short_of_depth = false;
      for (int round = 0; round < 6; ++round) {
        // The spacing rule keeps its share of the depth; past that the turns are shortened.
        const double need = need_for(turns);
        if (need > (1 - kMinDepthShare) * total) {
          for (Turn& t : turns) t.half *= (1 - kMinDepthShare) * total / need;
          short_of_depth = true;
        }
        settle_turns(p, camera, image, base, ends, turns, share, sc);
        // The bends into and out of each straight stretch must be gentler than the cap is thick.
        const ArcLength arc(sc.nurbs);
        bool bent = false;
        for (Turn& t : turns) {
          const double s = centre_s(sc, arc, t);
          const double r = bend_radius(sc.nurbs, arc, s - kBendWindow * t.half, s + kBendWindow * t.half);
          if (radius(t) > 0 && r < kBendMargin * radius(t)) {
            t.half *= std::clamp(kBendMargin * radius(t) / r, 1.2, 2.0);
            bent = true;
          }
        }
        if (!bent || short_of_depth) break;
      }
      const ArcLength arc(sc.nurbs);
      std::optional<std::size_t> tightest;  // the turn that bends tightest for its cap
      double tightest_r = 0, worst = 1;
      for (std::size_t k = 0; k < turns.size() && short_of_depth; ++k) {
        const Turn& t = turns[k];
        const double s = centre_s(sc, arc, t);
        const double r = bend_radius(sc.nurbs, arc, s - kBendWindow * t.half, s + kBendWindow * t.half);
        if (r < worst * radius(t)) tightest = k, tightest_r = r, worst = r / radius(t);
      }
      if (!tightest) break;
      CapAim& c = sc.caps[turns[*tightest].section];
      c.short_of_depth = true;
      c.bend_radius = tightest_r;
      c.why_not = fmt::format(
          "turning it toward the eye would bend the curve at radius {:.3g}, tighter than the cap's {:.3g}: "
          "depth.change leaves too little depth for it",
          tightest_r, radius(turns[*tightest]));
      turns.erase(turns.begin() + std::ptrdiff_t(*tightest));
    }
    // Nor is a turn that folds the tubes elsewhere or brings rows of the snake together (the depth
    // it takes flattens the rest) where the thesis's curve does not, or 10% more than it does: the
    // nearest to the worst place is given up.
    if (turns.empty() || !radii_known) break;
    place_sections(ends, turns, sc);
    const Clearance after = section_clearance(p, sc);
    // Worse than the thesis's curve: below 1 where it was clear, or 10% worse where it was not.
    auto worse = [](double now, double was) { return now < 1 && (was >= 1 || now < 0.9 * was); };
    const bool folds = worse(after.min_curvature_ratio, before.min_curvature_ratio);
    const bool touches = worse(after.min_gap_ratio, before.min_gap_ratio);
    if (!folds && !touches) break;
    const double worst_s = folds ? after.curvature_worst_s : after.gap_worst_s1;
    const ArcLength arc(sc.nurbs);
    std::size_t nearest = 0;
    double nearest_d = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < turns.size(); ++k) {
      const double s = centre_s(sc, arc, turns[k]);
      const double d = std::min(std::abs(s - worst_s), folds ? std::numeric_limits<double>::infinity()
                                                             : std::abs(s - after.gap_worst_s0));
      if (d < nearest_d) nearest = k, nearest_d = d;
    }
    CapAim& c = sc.caps[turns[nearest].section];
    c.short_of_depth = true;
    c.why_not = folds ? fmt::format(
                            "turning it toward the eye would fold the tube at arc length {:.0f} (radius of "
                            "curvature {:.2g} times the tube's): depth.change leaves too little depth for it",
                            after.curvature_worst_s, after.min_curvature_ratio)
                      : fmt::format(
                            "turning it toward the eye would bring the rows of the snake together (arc "
                            "lengths {:.0f} and {:.0f}): depth.change leaves too little depth for it",
                            after.gap_worst_s0, after.gap_worst_s1);
    turns.erase(turns.begin() + std::ptrdiff_t(nearest));
  }
  if (turns.empty()) {  // the thesis's curve
    sc.depths = base;
    assemble(p, camera, image, base, 1, turns, sc);
  }
  place_sections(ends, turns, sc);
  const ArcLength arc(sc.nurbs);
  for (const Turn& t : turns) {
    CapAim& c = sc.caps[t.section];
    const double s = centre_s(sc, arc, t);
    c.turned = true;
    c.half_length = t.half;
    c.bend_radius = bend_radius(sc.nurbs, arc, s - kBendWindow * t.half, s + kBendWindow * t.half);
    c.moved = s / arc.total() - ends[t.section];
  }
}

}  // namespace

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
  // Step 2: move nodes in 2D, assign depths; step 3: lift them to 3D, the NURBS curve.
  sc.pixels = moved_pixels(sc.grid, sc.path.nodes, p.moves);
  sc.depths = depth_spacing(int(sc.pixels.size()), p.spacing, p.depth_change);
  std::vector<Turn> none;
  assemble(p, camera, image, sc.depths, 1, none, sc);
  // Step 4: sections by arc-length fractions.
  const std::vector<double> lengths = section_lengths.empty() ? std::vector<double>{1.0} : section_lengths;
  const double sum = std::accumulate(lengths.begin(), lengths.end(), 0.0);
  std::vector<double> ends;
  double at = 0;
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    if (!(lengths[k] > 0))
      throw InputError("", "sections[" + std::to_string(k) + "].length", "a length > 0 expected");
    at += lengths[k];
    ends.push_back(at / sum);
  }
  ends.back() = 1.0;
  sc.caps.assign(ends.size(), {});
  sc.cap_facing_deg = p.cap_facing_deg;
  sc.cap_tilt_deg = p.cap_tilt_deg;
  // Step 5: every section's end turned toward the eye, where that shows more caps than the thesis's
  // curve (or as many and the nearest, which it does not) without turning one that faced the eye
  // there to show its back.
  place_sections(ends, none, sc);
  CurveMetrics m;
  if (p.cap_facing && sc.pixels.size() >= 2) {
    const SnakingCurve thesis = sc;
    turn_caps(p, camera, image, ends, sc);
    const CurveMetrics was = measure_curve(thesis, camera, image, 200),
                       is = measure_curve(sc, camera, image, 200);
    const auto facing = [](const CurveMetrics& x) {
      return std::count(x.cap_faces.begin(), x.cap_faces.end(), true);
    };
    bool better = facing(is) > facing(was) ||
                  (facing(is) == facing(was) && is.cap_faces.back() && !was.cap_faces.back());
    if (facing(is) == facing(was) && !better &&
        std::any_of(p.section_radius.begin(), p.section_radius.end(), [](double r) { return r > 0; })) {
      // As many caps either way: the curve whose tubes clear it, if only one does.
      const Clearance a = section_clearance(p, thesis), b = section_clearance(p, sc);
      better = a.min_curvature_ratio < 1 && b.min_curvature_ratio >= 1 &&
               b.min_gap_ratio >= std::min(1.0, a.min_gap_ratio);
    }
    for (std::size_t k = 0; k < ends.size(); ++k)
      if (was.cap_view_angle_deg[k] <= 90 && is.cap_view_angle_deg[k] > 90) better = false;
    if (!better) {
      std::vector<CapAim> caps = thesis.caps;
      for (std::size_t k = 0; k < caps.size(); ++k)
        if (sc.caps[k].short_of_depth) caps[k] = sc.caps[k], caps[k].turned = false;
      sc = thesis;
      sc.caps = caps;
    }
    m = better ? is : was;
  } else {
    m = measure_curve(sc, camera, image, 200);
  }
  // Why a cap that does not face the eye does not: the scene's own choices first.
  for (std::size_t k = 0; k < sc.caps.size(); ++k) {
    std::string& why = sc.caps[k].why_not;
    if (m.cap_faces[k]) {
      why.clear();
      continue;
    }
    if (!p.cap_facing)
      why = "curve.cap_facing is false";
    else if (k + 1 == sc.caps.size() && p.end_tangent)
      why = "curve.end_tangent fixes the end's direction";
    else if (why.empty())
      why = fmt::format("the curve turns only to {:.0f} deg of the eye here", m.cap_view_angle_deg[k]);
  }
  return sc;
}

}  // namespace serpentine
