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
#include "serpentine/core/geometry.h"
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

// The graph's loops (edges off the tree closing a cycle longer than a spur) and its branches (the
// pruned tree), into `out`; which nodes the pruning left.
std::vector<char> loops_and_pruning(const SkeletonGraph& graph, const Tree& tree,
                                    const std::vector<std::pair<int, int>>& off_tree, int root,
                                    const std::vector<int>& f0, double spur_length, SkeletonPath& out) {
  const std::size_t n = graph.nodes.size();
  std::vector<char> in_component(n, 0);
  for (std::size_t v = 0; v < n; ++v) in_component[v] = f0[v] >= 0 || int(v) == root;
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
  // Branches: the tree with its loops closed again (an edge for each loop counted) and its spurs pruned (leaf
  // chains shorter than a spur, shortest first, again until none is left); its junctions and its leaves
  // beyond two.
  std::vector<std::vector<std::pair<int, double>>> pruning = tree.adjacent;
  for (const auto& [u, v] : loops) {
    const double w = (graph.nodes[std::size_t(u)] - graph.nodes[std::size_t(v)]).norm();
    pruning[std::size_t(u)].emplace_back(v, w), pruning[std::size_t(v)].emplace_back(u, w);
  }
  std::vector<int> degree(n, 0);
  for (std::size_t v = 0; v < n; ++v)
    if (in_component[v]) degree[v] = int(pruning[v].size());
  for (bool pruned = true; pruned;) {
    pruned = false;
    struct Chain {
      double length;
      std::vector<int> nodes;  // leaf first
      int junction;
    };
    std::vector<Chain> chains;
    for (std::size_t leaf = 0; leaf < n; ++leaf) {
      if (degree[leaf] != 1) continue;
      Chain c{0, {int(leaf)}, -1};
      for (int from = -1, at = int(leaf);;) {
        int next = -1;
        for (const auto& [v, w] : pruning[std::size_t(at)])
          if (v != from && degree[std::size_t(v)] > 0) next = v, c.length += w;
        if (next < 0) break;  // the whole tree is one chain
        if (degree[std::size_t(next)] >= 3) {
          c.junction = next;
          break;
        }
        c.nodes.push_back(next);
        from = at, at = next;
      }
      if (c.junction >= 0 && c.length < spur_length) chains.push_back(std::move(c));
    }
    std::stable_sort(chains.begin(), chains.end(),
                     [](const Chain& x, const Chain& y) { return x.length < y.length; });
    for (const Chain& c : chains) {
      if (degree[std::size_t(c.junction)] < 3) continue;  // an earlier spur of this round took it
      for (int v : c.nodes) degree[std::size_t(v)] = 0;
      --degree[std::size_t(c.junction)];
      pruned = true;
    }
  }
  int leaves = 0;
  std::vector<char> live(n, 0);
  for (std::size_t v = 0; v < n; ++v) {
    leaves += degree[v] == 1;
    out.branch_nodes += degree[v] >= 3;
    live[v] = degree[v] > 0;
  }
  out.branches = std::max(0, leaves - 2);
  return live;
}

}  // namespace

SkeletonPath main_path(const SkeletonGraph& graph, double spur_length,
                       const std::optional<std::pair<Vec3, Vec3>>& ends) {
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
  std::stable_sort(edges.begin(), edges.end(),
                   [&](const auto& a, const auto& b) { return length(a) < length(b); });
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
  const auto [d0, f0] = tree.distances({root});
  auto nearest = [&](const Vec3& q) {
    int best = root;
    for (std::size_t v = 0; v < n; ++v)
      if (std::isfinite(d0[v]) &&
          (graph.nodes[v] - q).squaredNorm() < (graph.nodes[std::size_t(best)] - q).squaredNorm())
        best = int(v);
    return best;
  };
  // Loops and branches first: the main path runs between the pruned tree's leaves, so that a fork
  // a skeleton grows into a rounded or flat end (a thinning's spur to a flat face's rim) is not
  // where it ends.
  const std::vector<char> live = loops_and_pruning(graph, tree, off_tree, root, f0, spur_length, out);
  Tree pruned;
  pruned.adjacent.resize(n);
  for (std::size_t v = 0; v < n; ++v)
    if (live[v])
      for (const auto& [u, w] : tree.adjacent[v])
        if (live[std::size_t(u)]) pruned.adjacent[v].emplace_back(u, w);
  const bool any_live = std::any_of(live.begin(), live.end(), [](char c) { return c != 0; });
  const Tree& searched = any_live ? pruned : tree;
  const int start = any_live ? int(std::find(live.begin(), live.end(), 1) - live.begin()) : root;
  // The longest path: the farthest node from any node, then the farthest from that one.
  const std::vector<double> ds = searched.distances({start}).first;
  auto farthest_from = [&](const std::vector<double>& d, int from) {
    int best = from;
    for (std::size_t v = 0; v < n; ++v)
      if (std::isfinite(d[v]) && d[v] > d[std::size_t(best)]) best = int(v);
    return best;
  };
  const int a = ends ? nearest(ends->first) : farthest_from(ds, start);
  const auto [da, fa] = tree.distances({a});
  const int b = ends ? nearest(ends->second) : farthest_from(searched.distances({a}).first, a);
  std::vector<int> path;
  for (int v = b; v >= 0; v = fa[std::size_t(v)]) path.push_back(v);
  std::reverse(path.begin(), path.end());  // a to b
  for (int v : path) out.points.push_back(graph.nodes[std::size_t(v)]);

  const auto [hang, hang_from] = tree.distances(path);
  // An end chosen by the user is at a tip when a leaf lies within a spur of it.
  for (int end = 0; end < 2 && ends; ++end) {
    const auto [d, from] = tree.distances({end == 0 ? a : b});
    bool tip = false;
    for (std::size_t v = 0; v < n; ++v) tip = tip || (tree.adjacent[v].size() == 1 && d[v] <= spur_length);
    out.at_tip[std::size_t(end)] = tip;
  }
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
  return out;
}

const char* path_end_name(PathEnd::Kind kind) {
  switch (kind) {
    case PathEnd::Kind::rounded:
      return "rounded";
    case PathEnd::Kind::flat:
      return "flat";
    case PathEnd::Kind::open:
      return "open";
    case PathEnd::Kind::tip:
      return "tip";
    case PathEnd::Kind::inner:
      return "inner";
  }
  return "tip";
}

double median_radius(const std::vector<Vec3>& path, const SurfaceQuery& surface) {
  std::vector<double> radii;
  for (const Vec3& p : resample_polyline(path, 15)) radii.push_back(surface.distance(p));
  std::nth_element(radii.begin(), radii.begin() + 7, radii.end());
  return radii[7];
}

namespace {

// The sphere through points by algebraic least squares (|v|^2 = 2 c.v + k, k = R^2 - |c|^2).
std::optional<std::pair<Vec3, double>> fit_sphere(const std::vector<Vec3>& points) {
  Eigen::MatrixXd a(Eigen::Index(points.size()), 4);
  Eigen::VectorXd b(Eigen::Index(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) {
    a.row(Eigen::Index(i)) << 2 * points[i].x(), 2 * points[i].y(), 2 * points[i].z(), 1;
    b(Eigen::Index(i)) = points[i].squaredNorm();
  }
  const Eigen::Vector4d x = a.colPivHouseholderQr().solve(b);
  const Vec3 c = x.head<3>();
  const double r2 = x(3) + c.squaredNorm();
  if (!(r2 > 0) || !c.allFinite()) return std::nullopt;
  return std::pair{c, std::sqrt(r2)};
}

// Points past the plane through `c` across `dir` go; `c` becomes the end.
void end_at(std::vector<Vec3>& path, const Vec3& c, const Vec3& dir) {
  while (path.size() > 2 && (path.front() - c).dot(dir) > -1e-9) path.erase(path.begin());
  path.insert(path.begin(), c);
}

}  // namespace

std::array<PathEnd, 2> extend_path_ends(std::vector<Vec3>& path, const TriangleMesh& mesh,
                                        const std::vector<OpenEnd>& open_ends, std::array<bool, 2> at_tip) {
  return extend_path_ends(path, mesh, SurfaceQuery(mesh), open_ends, at_tip);
}

std::array<PathEnd, 2> extend_path_ends(std::vector<Vec3>& path, const TriangleMesh& mesh,
                                        const SurfaceQuery& surface, const std::vector<OpenEnd>& open_ends,
                                        std::array<bool, 2> at_tip) {
  std::array<PathEnd, 2> result;
  if (path.empty()) return result;
  result[0].point = path.front(), result[1].point = path.back();
  if (path.size() < 2 || surface.empty()) return result;
  auto surface_distances = [&](const Vec3& p, const Vec3& dir) {
    return std::pair{surface.distance(p), surface.ahead(p, dir)};
  };
  const double typical = median_radius(path, surface);
  for (int end = 0; end < 2; ++end) {
    if (end == 1) std::reverse(path.begin(), path.end());
    PathEnd& out = result[std::size_t(end)];
    out.radius = surface.distance(path.front());
    if (!at_tip[std::size_t(end)]) {
      out.kind = PathEnd::Kind::inner;
      continue;
    }
    // Trim the end back to where the structure is about as thick as it is nearby (three quarters
    // of the thickest within four radii): the forks a skeleton grows into a rounded end, the
    // curve a thinning bends to a flat end's rim, and a spur to the side wall all run where the
    // surface closes in, and an axis ends within a quarter radius of the cap's centre.
    double run = 0, thickest = 0;
    std::vector<double> radii;
    for (std::size_t i = 0; i < path.size(); ++i) {
      radii.push_back(surface.distance(path[i]));
      if (i > 0) run += (path[i] - path[i - 1]).norm();
      thickest = std::max(thickest, radii.back());
      if (run > 4 * std::max(thickest, typical)) break;
    }
    std::size_t cut = 0;
    while (cut + 2 < path.size() && cut < radii.size() && radii[cut] < 0.75 * thickest) ++cut;
    path.erase(path.begin(), path.begin() + std::ptrdiff_t(cut));
    const double radius = cut < radii.size() ? radii[cut] : surface.distance(path.front());
    out.radius = radius;
    // The end's tangent: the principal direction of the path over 1.5 radii from the end (a
    // staircase of voxels tilts a two-point tangent), pointing out.
    std::size_t back = 1;
    for (run = 0; back + 1 < path.size() && run < 1.5 * radius; ++back)
      run += (path[back] - path[back - 1]).norm();
    Vec3 mean = Vec3::Zero();
    for (std::size_t i = 0; i <= back; ++i) mean += path[i] / double(back + 1);
    Eigen::Matrix3d spread = Eigen::Matrix3d::Zero();
    for (std::size_t i = 0; i <= back; ++i) spread += (path[i] - mean) * (path[i] - mean).transpose();
    Vec3 dir = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(spread).eigenvectors().col(2);
    if (dir.dot(path.front() - path[back]) < 0) dir = -dir;
    if (!dir.allFinite() || !((path.front() - path[back]).norm() > 0)) continue;
    // An open boundary loop ahead, within two of its radii: the end is its centre.
    const OpenEnd* open = nullptr;
    for (const OpenEnd& o : open_ends) {
      const double d = (o.centre - path.front()).norm();
      if (d < 2 * o.radius + radius && (!open || d < (open->centre - path.front()).norm())) open = &o;
    }
    if (open) {
      const Vec3 outward = open->normal.dot(dir) >= 0 ? open->normal : Vec3(-open->normal);
      end_at(path, open->centre, outward);
      out.kind = PathEnd::Kind::open;
      out.point = path.front();
      continue;
    }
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
    // Flat or rounded: the surface ahead within 0.8 of the radius of the axis, fitted by a plane
    // and by a sphere; a flat end, whose plane fits better, ends at its face's centre (the end
    // projected onto the plane, so that a tilted tangent does not move it across the face).
    std::vector<Vec3> face;
    for (const Vec3& v : mesh.positions) {
      const Vec3 d = v - path.front();
      if (d.dot(dir) > 0 && d.norm() < 2.5 * radius && (d - d.dot(dir) * dir).norm() < 0.8 * radius)
        face.push_back(v);
    }
    if (face.size() >= 8) {
      Vec3 centroid = Vec3::Zero();
      for (const Vec3& v : face) centroid += v / double(face.size());
      Eigen::Matrix3d scatter = Eigen::Matrix3d::Zero();
      for (const Vec3& v : face) scatter += (v - centroid) * (v - centroid).transpose();
      const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(scatter);
      const Vec3 normal = eig.eigenvectors().col(0);
      double plane_error = 0, sphere_error = std::numeric_limits<double>::infinity();
      for (const Vec3& v : face) plane_error += std::abs((v - centroid).dot(normal)) / double(face.size());
      // A sphere of about the radius (a plane is a sphere too, of a radius without end).
      if (const auto sphere = fit_sphere(face);
          sphere && sphere->second > 0.5 * radius && sphere->second < 1.5 * radius) {
        sphere_error = 0;
        for (const Vec3& v : face)
          sphere_error += std::abs((v - sphere->first).norm() - sphere->second) / double(face.size());
      }
      if (plane_error < sphere_error && std::abs(normal.dot(dir)) > 0.7) {
        // The face's centre: the centroid of the surface on its plane within 1.5 radii (the disc
        // and its rim, whole even when the end lies off the axis), and the plane fitted again to
        // the disc around it, three times: a tilted tangent first takes some wall for face.
        Vec3 centre = centroid, axis = normal;
        for (int round = 0; round < 3; ++round) {
          std::vector<Vec3> disc;
          for (const Vec3& v : mesh.positions) {
            const Vec3 d = v - centre;
            if (std::abs(d.dot(axis)) < 0.15 * radius && (d - d.dot(axis) * axis).norm() < 1.5 * radius)
              disc.push_back(v);
          }
          if (disc.size() < 8) break;
          Vec3 mid = Vec3::Zero();
          for (const Vec3& v : disc) mid += v / double(disc.size());
          Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
          for (const Vec3& v : disc)
            if (((v - mid) - (v - mid).dot(axis) * axis).norm() < 0.8 * radius)
              cov += (v - mid) * (v - mid).transpose();
          const Vec3 refit = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(cov).eigenvectors().col(0);
          centre = mid;
          if (refit.allFinite() && std::abs(refit.dot(axis)) > 0.9)
            axis = refit.dot(axis) > 0 ? refit : Vec3(-refit);
        }
        end_at(path, centre, dir);
        out.kind = PathEnd::Kind::flat;
        out.point = path.front();
        continue;
      }
    }
    // A rounded end is a cap of a sphere centred where the medial axis ends: fit one to the surface
    // ahead of the end (vertices past its plane, within 2.5 radii) and end there. A ragged end fits
    // no sphere of about the radius, and keeps the extension's end.
    for (int iteration = 0; iteration < 3; ++iteration) {
      const Vec3 e = path.front();
      std::vector<Vec3> cap;
      for (const Vec3& v : mesh.positions)
        if ((v - e).dot(dir) > 0 && (v - e).norm() < 2.5 * radius) cap.push_back(v);
      if (cap.size() < 12) break;
      const auto sphere = fit_sphere(cap);
      if (!sphere) break;
      const auto [c, r] = *sphere;
      if (r > 1.5 * radius || r < 0.5 * radius || (c - e).norm() > radius) break;
      end_at(path, c, dir);
      out.kind = PathEnd::Kind::rounded;
      if ((c - e).norm() < 0.01 * radius) break;
    }
    out.point = path.front();
  }
  std::reverse(path.begin(), path.end());  // back to the original direction
  return result;
}

Medialness medialness(const std::vector<Vec3>& path, const SurfaceQuery& surface, double voxel) {
  Medialness m;
  if (path.size() < 2 || surface.empty()) return m;
  double length = 0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  std::vector<double> radii;
  double sum = 0;
  for (const Vec3& p : resample_polyline(path, std::max(2, int(std::ceil(length / voxel)) + 1))) {
    const Vec3 q = surface.closest(p);
    const double r = (p - q).norm();
    if (r < 0.5 * voxel) continue;
    const double away = surface.ahead(p, (p - q) / r);
    const double off = std::isfinite(away) ? std::max(0.0, 0.5 * (away - r)) : r;
    sum += off, m.off_centre_max = std::max(m.off_centre_max, off);
    radii.push_back(r);
  }
  if (radii.empty()) return m;
  m.off_centre_mean = sum / double(radii.size());
  double mean = 0, var = 0;
  for (double r : radii) mean += r / double(radii.size());
  for (double r : radii) var += (r - mean) * (r - mean) / double(radii.size());
  std::nth_element(radii.begin(), radii.begin() + long(radii.size() / 2), radii.end());
  m.radius_spread = std::sqrt(var) / radii[radii.size() / 2];
  return m;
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
  points.front() = path.front(), points.back() = path.back();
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
  const SkeletonGraph& first = out.used == SkeletonMethod::thinning ? *out.thinned : out.flow->graph;
  const std::vector<Vec3> longest = main_path(first, 0, options.ends).points;
  if (longest.size() < 2) throw InputError(source, "skeleton", "a skeleton longer than one point expected");
  const SurfaceQuery query(surface);
  out.spur_length = std::max(3 * out.voxel, 2 * median_radius(longest, query));
  const std::vector<OpenEnd> open_ends = out.flow ? out.flow->repair.open_ends : std::vector<OpenEnd>{};
  std::array<PathEnd, 2> flow_ends{}, thin_ends{};
  if (out.flow) {
    out.flow_path = main_path(out.flow->graph, out.spur_length, options.ends);
    flow_ends = extend_path_ends(out.flow_path->points, surface, query, open_ends, out.flow_path->at_tip);
    out.flow_medialness = medialness(out.flow_path->points, query, out.voxel);
  }
  if (out.thinned) {
    out.thin_path = main_path(*out.thinned, out.spur_length, options.ends);
    thin_ends = extend_path_ends(out.thin_path->points, surface, query, open_ends, out.thin_path->at_tip);
    out.thin_medialness = medialness(out.thin_path->points, query, out.voxel);
  }
  // The choice, when both ran and none was asked for: the one nearer the inscribed balls' centres
  // (docs/skeletons.md, "The choice"); within a tenth of a voxel, the flow, whose ends came nearer
  // the truth on the shapes tested.
  if (options.method != SkeletonMethod::automatic) {
    out.reason = "asked for";
  } else if (out.flow_path && out.thin_path) {
    const double flow_off = out.flow_medialness->off_centre_mean / out.voxel;
    const double thin_off = out.thin_medialness->off_centre_mean / out.voxel;
    const bool thin = thin_off + 0.1 < flow_off;
    out.used = thin ? SkeletonMethod::thinning : SkeletonMethod::mcf;
    out.reason = fmt::format("{}: off the medial axis by {:.2f} voxels on average against the {}'s {:.2f}",
                             thin ? "more medial" : "as medial or more", thin ? thin_off : flow_off,
                             thin ? "flow" : "thinning", thin ? flow_off : thin_off);
  } else {
    out.reason = mask ? "the thinning of the mask (the flow did not run)" : "a mesh alone: the flow";
  }
  out.path = out.used == SkeletonMethod::thinning ? *out.thin_path : *out.flow_path;
  out.ends = out.used == SkeletonMethod::thinning ? thin_ends : flow_ends;
  if (out.path.points.size() < 2)
    throw InputError(source, "skeleton", "a skeleton longer than one point expected");
  out.curve = smooth_skeleton(out.path.points, out.voxel, options.levels);
  if (out.flow_path && out.thin_path) {
    out.agreement = compare_polylines(out.flow_path->points, out.thin_path->points, 0.25 * out.voxel);
    const double h = out.agreement->hausdorff / out.voxel;
    if (h > options.max_disagreement_voxels)
      out.warnings.push_back(
          fmt::format("the two skeletons disagree by {:.1f} voxels (Hausdorff; more than {}); using {} ({})",
                      h, options.max_disagreement_voxels, skeleton_method_name(out.used), out.reason));
  }
  if (out.path.branches > 0)
    out.warnings.push_back(
        fmt::format("the structure is branched ({} side branch{} at {} junction{}); the main path is used",
                    out.path.branches, out.path.branches == 1 ? "" : "es", out.path.branch_nodes,
                    out.path.branch_nodes == 1 ? "" : "s"));
  if (out.path.loops > 0)
    out.warnings.push_back(
        fmt::format("the skeleton has {} loops; cut where the tree leaves them", out.path.loops));
  return out;
}

}  // namespace serpentine
