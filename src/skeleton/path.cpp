// SPDX-License-Identifier: GPL-3.0-or-later
// From a skeleton graph to the smoothed curve: the main path, reverse subdivision, comparison.
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>
#include <tuple>

#include "serpentine/core/error.h"
#include "serpentine/skeleton/skeleton.h"

namespace serpentine {
namespace {

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int a) {
    while (parent[std::size_t(a)] != a)
      a = parent[std::size_t(a)] = parent[std::size_t(parent[std::size_t(a)])];
    return a;
  }
  bool unite(int a, int b) {
    a = find(a), b = find(b);
    if (a == b) return false;
    parent[std::size_t(a)] = b;
    return true;
  }
};

struct Tree {
  std::vector<std::vector<std::pair<int, double>>> adjacent;
  // Distances (world units) from `sources` along the tree, and each node's predecessor.
  std::pair<std::vector<double>, std::vector<int>> distances(const std::vector<int>& sources) const {
    std::vector<double> d(adjacent.size(), std::numeric_limits<double>::infinity());
    std::vector<int> from(adjacent.size(), -1);
    std::vector<int> stack;
    for (int s : sources) d[std::size_t(s)] = 0, stack.push_back(s);
    while (!stack.empty()) {  // a tree: every node is reached once, by its only path
      const int u = stack.back();
      stack.pop_back();
      for (const auto& [v, w] : adjacent[std::size_t(u)])
        if (d[std::size_t(v)] > d[std::size_t(u)] + w) {
          d[std::size_t(v)] = d[std::size_t(u)] + w;
          from[std::size_t(v)] = u;
          stack.push_back(v);
        }
    }
    return {d, from};
  }
};

}  // namespace

SkeletonPath main_path(const SkeletonGraph& graph, double spur_length) {
  SkeletonPath out;
  const std::size_t n = graph.nodes.size();
  if (n == 0) {
    out.components = 0;
    return out;
  }
  // The largest component.
  UnionFind all(n);
  for (const auto& [a, b] : graph.edges) all.unite(a, b);
  std::vector<int> size(n, 0);
  for (std::size_t v = 0; v < n; ++v) ++size[std::size_t(all.find(int(v)))];
  out.components = std::size_t(std::count_if(size.begin(), size.end(), [](int s) { return s > 0; }));
  const int root = int(std::max_element(size.begin(), size.end()) - size.begin());
  // Its shortest-edge spanning tree (Kruskal): of a voxel staircase's triangles it keeps the face
  // steps; a loop is cut where the tree leaves it.
  std::vector<std::pair<int, int>> edges;
  for (const auto& e : graph.edges)
    if (all.find(e.first) == root && e.first != e.second) edges.push_back(e);
  auto length = [&](const std::pair<int, int>& e) {
    return (graph.nodes[std::size_t(e.first)] - graph.nodes[std::size_t(e.second)]).norm();
  };
  std::sort(edges.begin(), edges.end(), [&](const auto& a, const auto& b) { return length(a) < length(b); });
  UnionFind tree_sets(n);
  Tree tree;
  tree.adjacent.resize(n);
  std::vector<std::pair<int, int>> off_tree;
  for (const auto& e : edges) {
    if (tree_sets.unite(e.first, e.second)) {
      tree.adjacent[std::size_t(e.first)].emplace_back(e.second, length(e));
      tree.adjacent[std::size_t(e.second)].emplace_back(e.first, length(e));
    } else {
      off_tree.push_back(e);
    }
  }
  // The longest path: the farthest node from any node, then the farthest from that one.
  const auto [d0, f0] = tree.distances({root});
  auto farthest = [&](const std::vector<double>& d) {
    int best = root;
    for (std::size_t v = 0; v < n; ++v)
      if (std::isfinite(d[v]) && d[v] > d[std::size_t(best)]) best = int(v);
    return best;
  };
  const int a = farthest(d0);
  const auto [da, fa] = tree.distances({a});
  const int b = farthest(da);
  std::vector<int> path;
  for (int v = b; v >= 0; v = fa[std::size_t(v)]) path.push_back(v);
  std::reverse(path.begin(), path.end());  // a to b
  for (int v : path) out.points.push_back(graph.nodes[std::size_t(v)]);

  // Branches: leaves of the tree hanging more than a spur's length off the main path.
  const auto [hang, hang_from] = tree.distances(path);
  for (std::size_t v = 0; v < n; ++v)
    if (tree.adjacent[v].size() == 1 && hang[v] > 0 && std::isfinite(hang[v]) && hang[v] >= spur_length)
      ++out.branches;
  // Each node's attachment, and how far its subtree reaches: outward from the path breadth first
  // (a node after its predecessor), then back.
  out.hang = hang;
  out.attachment.assign(n, -1);
  std::vector<int> outward;
  for (int v : path) out.attachment[std::size_t(v)] = v, outward.push_back(v);
  for (std::size_t i = 0; i < outward.size(); ++i)
    for (const auto& [v, w] : tree.adjacent[std::size_t(outward[i])])
      if (out.attachment[std::size_t(v)] < 0) {
        out.attachment[std::size_t(v)] = out.attachment[std::size_t(outward[i])];
        outward.push_back(v);
      }
  std::vector<double> reach(hang);
  for (auto it = outward.rbegin(); it != outward.rend(); ++it) {
    const int up = hang_from[std::size_t(*it)];
    if (up >= 0) reach[std::size_t(up)] = std::max(reach[std::size_t(up)], reach[std::size_t(*it)]);
  }
  out.in_branch.assign(n, 0);
  for (int v : outward)
    out.in_branch[std::size_t(v)] = hang[std::size_t(v)] > 0 && reach[std::size_t(v)] >= spur_length;
  // Loops: edges off the tree closing a cycle longer than a spur; those whose ends lie within a
  // spur's length of a loop already counted close the same loop.
  std::vector<int> depth_parent = f0;
  std::vector<int> hops(n, 0);
  {
    std::vector<int> order{root};
    for (std::size_t i = 0; i < order.size(); ++i)
      for (const auto& [v, w] : tree.adjacent[std::size_t(order[i])])
        if (v != depth_parent[std::size_t(order[i])])
          hops[std::size_t(v)] = hops[std::size_t(order[i])] + 1, order.push_back(v);
  }
  std::vector<std::pair<int, int>> loops;
  for (const auto& [u, v] : off_tree) {
    double cycle = (graph.nodes[std::size_t(u)] - graph.nodes[std::size_t(v)]).norm();
    int x = u, y = v;
    while (x != y && cycle <= spur_length) {
      int& deeper = hops[std::size_t(x)] >= hops[std::size_t(y)] ? x : y;
      const int up = depth_parent[std::size_t(deeper)];
      cycle += (graph.nodes[std::size_t(deeper)] - graph.nodes[std::size_t(up)]).norm();
      deeper = up;
    }
    if (cycle <= spur_length) continue;
    const bool known = std::any_of(loops.begin(), loops.end(), [&](const auto& l) {
      return (graph.nodes[std::size_t(l.first)] - graph.nodes[std::size_t(u)]).norm() <= spur_length;
    });
    if (!known) loops.emplace_back(u, v);
  }
  out.loops = int(loops.size());
  return out;
}

void extend_path_ends(std::vector<Vec3>& path, const TriangleMesh& mesh) {
  if (path.size() < 2 || mesh.triangles.empty()) return;
  const SurfaceQuery surface(mesh);
  auto surface_distances = [&](const Vec3& p, const Vec3& dir) {
    return std::pair{surface.distance(p), surface.ahead(p, dir)};
  };
  for (int end = 0; end < 2; ++end) {
    if (end == 1) std::reverse(path.begin(), path.end());
    // Trim the end to the first point whose inscribed ball does not reach the end: the forks a
    // skeleton grows into a rounded end lie inside it. Then the tangent over one radius more.
    double run = 0, radius = 0;
    std::size_t cut = 0;
    for (; cut + 2 < path.size(); ++cut) {
      radius = surface.distance(path[cut]);
      if (run >= radius) break;
      run += (path[cut + 1] - path[cut]).norm();
    }
    path.erase(path.begin(), path.begin() + std::ptrdiff_t(cut));
    std::size_t back = 1;
    for (run = 0; back + 1 < path.size() && run < radius; ++back) run += (path[back] - path[back - 1]).norm();
    const Vec3 dir = (path.front() - path[back]).normalized();
    if (!dir.allFinite()) continue;
    // Steps of a tenth of the radius while the surface ahead is farther than the surface around by
    // more than the staircase of a voxelized surface can fake (0.15 radius). Past a rounded end's
    // centre the two are equal, so the end stops within that of the centre.
    auto [side, ahead] = surface_distances(path.front(), dir);
    const double step = 0.1 * radius, slack = 0.15 * radius;
    for (double moved = 0; ahead > side + slack && moved < 3 * radius && std::isfinite(ahead);
         moved += step) {
      const Vec3 next = path.front() + std::min(step, ahead - side - slack) * dir;
      path.insert(path.begin(), next);
      std::tie(side, ahead) = surface_distances(next, dir);
    }
    // A rounded end is a cap of a sphere centred where the medial axis ends: fit one to the surface
    // ahead of the end (vertices past its plane, within 2.5 radii) and end there. A flat or ragged
    // end fits no sphere of about the radius, and keeps the extension's end.
    for (int iteration = 0; iteration < 3; ++iteration) {
      const Vec3 e = path.front();
      std::vector<Vec3> cap;
      for (const Vec3& v : mesh.positions)
        if ((v - e).dot(dir) > 0 && (v - e).norm() < 2.5 * radius) cap.push_back(v);
      if (cap.size() < 12) break;
      Eigen::MatrixXd a(Eigen::Index(cap.size()), 4);
      Eigen::VectorXd b(Eigen::Index(cap.size()));
      for (std::size_t i = 0; i < cap.size(); ++i) {  // |v|^2 = 2 c.v + k, k = R^2 - |c|^2
        a.row(Eigen::Index(i)) << 2 * cap[i].x(), 2 * cap[i].y(), 2 * cap[i].z(), 1;
        b(Eigen::Index(i)) = cap[i].squaredNorm();
      }
      const Eigen::Vector4d x = a.colPivHouseholderQr().solve(b);
      const Vec3 c = x.head<3>();
      const double r2 = x(3) + c.squaredNorm();
      if (!(r2 > 0) || !c.allFinite()) break;
      const double r = std::sqrt(r2);
      if (r > 1.5 * radius || r < 0.5 * radius || (c - e).norm() > radius) break;
      // Points past the centre's plane go; the centre is the new end.
      while (path.size() > 2 && (path.front() - c).dot(dir) > 0) path.erase(path.begin());
      path.insert(path.begin(), c);
      if ((c - e).norm() < 0.01 * radius) break;
    }
  }
  std::reverse(path.begin(), path.end());  // back to the original direction
}

Eigen::MatrixXd subdivision_matrix(int coarse) {
  const int m = coarse, f = 2 * m - 1;
  Eigen::MatrixXd p = Eigen::MatrixXd::Zero(f, m);
  p(0, 0) = 1;
  p(f - 1, m - 1) = 1;
  for (int i = 1; i + 1 < m; ++i) p(2 * i, i - 1) = 1.0 / 8, p(2 * i, i) = 6.0 / 8, p(2 * i, i + 1) = 1.0 / 8;
  for (int i = 0; i + 1 < m; ++i) p(2 * i + 1, i) = p(2 * i + 1, i + 1) = 0.5;
  return p;
}

std::pair<Eigen::MatrixXd, Eigen::MatrixXd> reverse_subdivision_filters(int coarse) {
  const Eigen::MatrixXd p = subdivision_matrix(coarse);
  const Eigen::MatrixXd a = (p.transpose() * p).ldlt().solve(p.transpose());
  const Eigen::MatrixXd b = Eigen::MatrixXd::Identity(p.rows(), p.rows()) - p * a;
  return {a, b};
}

std::vector<Vec3> resample_polyline(const std::vector<Vec3>& line, int count) {
  std::vector<double> s{0};
  for (std::size_t i = 1; i < line.size(); ++i) s.push_back(s.back() + (line[i] - line[i - 1]).norm());
  std::vector<Vec3> out;
  std::size_t seg = 0;
  for (int k = 0; k < count; ++k) {
    const double t = s.back() * k / (count - 1);
    while (seg + 2 < line.size() && s[seg + 1] < t) ++seg;
    if (line.size() == 1) {
      out.push_back(line[0]);
      continue;
    }
    const double len = s[seg + 1] - s[seg];
    const double u = len > 0 ? std::clamp((t - s[seg]) / len, 0.0, 1.0) : 0.0;
    out.push_back(line[seg] + u * (line[seg + 1] - line[seg]));
  }
  return out;
}

namespace {
double polyline_length(const std::vector<Vec3>& line) {
  double l = 0;
  for (std::size_t i = 1; i < line.size(); ++i) l += (line[i] - line[i - 1]).norm();
  return l;
}
}  // namespace

NurbsCurve smooth_skeleton(const std::vector<Vec3>& path, double sample_spacing, int levels) {
  const int scale = 1 << levels;
  // k + 1 control points remain: at least four for a cubic.
  const int k = std::max(3, int(std::ceil(polyline_length(path) / sample_spacing / scale)));
  std::vector<Vec3> points = resample_polyline(path, k * scale + 1);
  for (int level = 0; level < levels; ++level) {
    const int coarse = (int(points.size()) + 1) / 2;
    const Eigen::MatrixXd a = reverse_subdivision_filters(coarse).first;
    Eigen::MatrixXd fine(points.size(), 3);
    for (std::size_t i = 0; i < points.size(); ++i) fine.row(Eigen::Index(i)) = points[i].transpose();
    const Eigen::MatrixXd c = a * fine;
    points.clear();
    for (Eigen::Index i = 0; i < c.rows(); ++i) points.emplace_back(c(i, 0), c(i, 1), c(i, 2));
  }
  return clamped_bspline(points);
}

namespace {
double distance_to_polyline(const Vec3& p, const std::vector<Vec3>& line) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < line.size(); ++i) {
    const Vec3 d = line[i + 1] - line[i];
    const double t = d.squaredNorm() > 0 ? std::clamp((p - line[i]).dot(d) / d.squaredNorm(), 0.0, 1.0) : 0.0;
    best = std::min(best, (p - (line[i] + t * d)).norm());
  }
  if (line.size() == 1) best = (p - line[0]).norm();
  return best;
}
}  // namespace

CurveDistance compare_polylines(const std::vector<Vec3>& a, const std::vector<Vec3>& b, double spacing) {
  CurveDistance out;
  double sum = 0;
  std::size_t count = 0;
  for (const auto* pair : {&a, &b}) {
    const auto& from = *pair;
    const auto& to = pair == &a ? b : a;
    const int samples = std::max(2, int(std::ceil(polyline_length(from) / spacing)) + 1);
    for (const Vec3& p : resample_polyline(from, samples)) {
      const double d = distance_to_polyline(p, to);
      out.hausdorff = std::max(out.hausdorff, d);
      sum += d;
      ++count;
    }
  }
  out.mean = sum / double(count);
  return out;
}

std::string skeleton_obj(const std::vector<std::pair<std::string, SkeletonGraph>>& graphs) {
  std::string out = "# Serpentine skeletons: OBJ lines in world coordinates\n";
  std::size_t base = 1;
  for (const auto& [name, g] : graphs) {
    out += fmt::format("o {}\n", name);
    for (const Vec3& p : g.nodes) out += fmt::format("v {:.6g} {:.6g} {:.6g}\n", p.x(), p.y(), p.z());
    for (const auto& [u, v] : g.edges)
      out += fmt::format("l {} {}\n", base + std::size_t(u), base + std::size_t(v));
    base += g.nodes.size();
  }
  return out;
}

SkeletonMethod parse_skeleton_method(const std::string& text, const std::string& source,
                                     const std::string& field) {
  if (text == "thinning") return SkeletonMethod::thinning;
  if (text == "mcf") return SkeletonMethod::mcf;
  throw InputError(source, field, "\"thinning\" or \"mcf\" expected, got '" + text + "'");
}

const char* skeleton_method_name(SkeletonMethod method) {
  return method == SkeletonMethod::thinning ? "thinning" : "mcf";
}

StructureSkeleton structure_skeleton(const TriangleMesh& mesh, const Volume* mask, double voxel,
                                     const std::string& source, const SkeletonOptions& options) {
  StructureSkeleton out;
  out.used = options.method == SkeletonMethod::automatic
                 ? (mask ? SkeletonMethod::thinning : SkeletonMethod::mcf)
                 : options.method;
  if (out.used == SkeletonMethod::thinning && !mask)
    throw InputError(source, "skeleton", "a volume expected for the thinning (a mesh has no mask: use mcf)");
  const bool thinning = mask && (out.used == SkeletonMethod::thinning || options.cross_check);
  const bool flow = out.used == SkeletonMethod::mcf || options.cross_check;
  if (flow) {
    out.flow = mcf_skeleton(mesh, options.mcf, source);
    for (const std::string& w : out.flow->repair.warnings) out.warnings.push_back(w);
    if (!out.flow->converged)
      out.warnings.push_back(fmt::format(
          "the flow stopped at its {} iterations before converging (raise the flow's iteration limit)",
          out.flow->iterations));
  }
  if (thinning) out.thinned = thin_mask(*mask);
  // The surface the inscribed radii are measured to: the flow's repaired mesh when it ran.
  const TriangleMesh& surface = out.flow ? out.flow->mesh : mesh;
  out.voxel = voxel;
  if (!(out.voxel > 0)) {  // a mesh alone: its mean edge stands in for the voxel
    double sum = 0;
    for (const auto& t : surface.triangles)
      sum += (surface.positions[std::size_t(t[0])] - surface.positions[std::size_t(t[1])]).norm();
    out.voxel = surface.triangles.empty() ? 1 : sum / double(surface.triangles.size());
  }
  const SkeletonGraph& used = out.used == SkeletonMethod::thinning ? *out.thinned : out.flow->graph;
  const std::vector<Vec3> longest = main_path(used, 0).points;
  if (longest.size() < 2) throw InputError(source, "skeleton", "a skeleton longer than one point expected");
  std::vector<double> radii;
  const SurfaceQuery query(surface);
  for (const Vec3& p : resample_polyline(longest, 15)) radii.push_back(query.distance(p));
  std::nth_element(radii.begin(), radii.begin() + long(radii.size() / 2), radii.end());
  out.spur_length = std::max(3 * out.voxel, 2 * radii[radii.size() / 2]);
  if (out.flow) {
    out.flow_path = main_path(out.flow->graph, out.spur_length);
    extend_path_ends(out.flow_path->points, surface);
  }
  if (out.thinned) {
    out.thin_path = main_path(*out.thinned, out.spur_length);
    extend_path_ends(out.thin_path->points, surface);
  }
  out.path = out.used == SkeletonMethod::thinning ? *out.thin_path : *out.flow_path;
  if (out.path.points.size() < 2)
    throw InputError(source, "skeleton", "a skeleton longer than one point expected");
  out.curve = smooth_skeleton(out.path.points, out.voxel, options.levels);
  if (out.flow_path && out.thin_path) {
    out.agreement = compare_polylines(out.flow_path->points, out.thin_path->points, 0.25 * out.voxel);
    const double h = out.agreement->hausdorff / out.voxel;
    if (h > options.max_disagreement_voxels)
      out.warnings.push_back(
          fmt::format("the two skeletons disagree by {:.1f} voxels (Hausdorff; more than {}); using {}", h,
                      options.max_disagreement_voxels, skeleton_method_name(out.used)));
  }
  if (out.path.branches > 0)
    out.warnings.push_back(fmt::format("the structure is branched ({} side branches); the main path is used",
                                       out.path.branches));
  if (out.path.loops > 0)
    out.warnings.push_back(
        fmt::format("the skeleton has {} loops; cut where the tree leaves them", out.path.loops));
  return out;
}

}  // namespace serpentine
