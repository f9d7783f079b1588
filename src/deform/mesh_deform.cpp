// SPDX-License-Identifier: GPL-3.0-or-later
// The sweep deformation of mesh vertices, the normals of the result, the fold checks on it, and the
// edge splitting that lets a coarse mesh bend (docs/deformation.md).

#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <queue>
#include <tuple>

#include "serpentine/core/error.h"
#include "serpentine/deform/deform.h"
#include "serpentine/volume/volume.h"

namespace serpentine {
namespace {

Vec3 face_normal(const TriangleMesh& m, const std::array<int, 3>& t) {
  const Vec3& a = m.positions[std::size_t(t[0])];
  return (m.positions[std::size_t(t[1])] - a).cross(m.positions[std::size_t(t[2])] - a);
}

/// Normals of `out` from its faces, summed over the vertices at one position whose input normals
/// (in `in`) agree: across UV seams, not across hard edges.
void seam_aware_normals(const TriangleMesh& in, TriangleMesh& out) {
  std::vector<Vec3> face_sum(out.positions.size(), Vec3::Zero());
  for (const auto& t : out.triangles) {
    const Vec3 n = face_normal(out, t);
    for (int v : t) face_sum[std::size_t(v)] += n;
  }
  const std::vector<int> id = weld_by_position(in);
  const bool had = in.normals.size() == in.positions.size();
  std::map<int, std::vector<int>> at;
  for (std::size_t v = 0; v < id.size(); ++v) at[id[v]].push_back(int(v));
  out.normals.assign(out.positions.size(), Vec3(0, 0, 1));
  for (const auto& [key, group] : at)
    for (int v : group) {
      Vec3 n = Vec3::Zero();
      for (int w : group)
        if (!had || in.normals[std::size_t(v)].dot(in.normals[std::size_t(w)]) > 0.999)
          n += face_sum[std::size_t(w)];
      if (n.norm() > 0) out.normals[std::size_t(v)] = n.normalized();
    }
}

}  // namespace

Vec3 carry(const SweepMap& map, const Vec3& p, const Anchor& anchor) {
  if (anchor.swept()) return map.forward(p);
  const Vec3 r = map.rigid(p, anchor.s);
  return anchor.weight >= 1 ? r : Vec3(anchor.weight * r + (1 - anchor.weight) * map.forward(p));
}

TriangleMesh deform_vertices(const TriangleMesh& mesh, const SweepMap& map,
                             const std::vector<Anchor>& anchors) {
  TriangleMesh out = mesh;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, out.positions.size(), 1024), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      out.positions[v] = carry(map, mesh.positions[v], v < anchors.size() ? anchors[v] : Anchor{});
  });
  seam_aware_normals(mesh, out);
  return out;
}

std::vector<char> folding_vertices(const TriangleMesh& mesh, const SweepMap& map,
                                   const std::vector<Anchor>& anchors) {
  const auto [lo, hi] = bounds(mesh);
  const double h = 1e-5 * std::max((hi - lo).norm(), 1e-9);  // the difference step
  std::vector<char> folds(mesh.positions.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, folds.size(), 256), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const Anchor a = v < anchors.size() ? anchors[v] : Anchor{};
      if (!a.swept() && a.weight >= 1) continue;  // a rigid motion never folds
      const Vec3& p = mesh.positions[v];
      const Vec3 f = carry(map, p, a);
      Eigen::Matrix3d j;
      for (int k = 0; k < 3; ++k) j.col(k) = (carry(map, p + h * Vec3::Unit(k), a) - f) / h;
      folds[v] = j.determinant() <= 0;
    }
  });
  return folds;
}

std::size_t folding_triangles(const TriangleMesh& mesh, const SweepMap& map,
                              const std::vector<Anchor>& anchors) {
  const std::vector<char> folds = folding_vertices(mesh, map, anchors);
  std::size_t n = 0;
  for (const auto& t : mesh.triangles)
    n += folds[std::size_t(t[0])] || folds[std::size_t(t[1])] || folds[std::size_t(t[2])];
  return n;
}

std::size_t carry_folds_rigidly(const TriangleMesh& mesh, const SweepMap& map, std::vector<Anchor>& anchors) {
  anchors.resize(mesh.positions.size());
  // The welded surface's edges, so a place grows across UV seams.
  const std::vector<int> id = weld_by_position(mesh);
  const std::size_t n = id.empty() ? 0 : std::size_t(*std::max_element(id.begin(), id.end())) + 1;
  std::vector<std::vector<int>> next(n), copies(n);
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = id[std::size_t(t[std::size_t(k)])], b = id[std::size_t(t[std::size_t((k + 1) % 3)])];
      next[std::size_t(a)].push_back(b), next[std::size_t(b)].push_back(a);
    }
  for (std::size_t v = 0; v < id.size(); ++v) copies[std::size_t(id[v])].push_back(int(v));
  auto at = [&](std::size_t u) -> const Vec3& { return mesh.positions[std::size_t(copies[u][0])]; };
  std::vector<char> carried(n, 0);
  for (int round = 0; round < 4; ++round) {
    const std::vector<char> folds = folding_vertices(mesh, map, anchors);
    std::vector<int> sources;
    std::vector<double> reach;
    for (std::size_t v = 0; v < folds.size(); ++v)
      if (folds[v]) {
        sources.push_back(id[v]);
        const Vec3 l = map.source().local(mesh.positions[v]);
        reach.push_back(std::hypot(l.y(), l.z()));
      }
    if (sources.empty()) break;
    // The blend is as wide as the folding places are far from the skeleton (half of it, median):
    // narrower and the blend itself would fold.
    std::nth_element(reach.begin(), reach.begin() + std::ptrdiff_t(reach.size() / 2), reach.end());
    const double width = std::max(0.5 * reach[reach.size() / 2], 1e-12);
    // Distances along the surface from the folding places, out to the blend's width.
    std::vector<double> d(n, std::numeric_limits<double>::infinity());
    using Item = std::pair<double, int>;
    std::priority_queue<Item, std::vector<Item>, std::greater<Item>> queue;
    for (int u : sources)
      if (d[std::size_t(u)] > 0) d[std::size_t(u)] = 0, queue.emplace(0.0, u);
    while (!queue.empty()) {
      const auto [du, u] = queue.top();
      queue.pop();
      if (du > d[std::size_t(u)]) continue;
      for (int w : next[std::size_t(u)]) {
        const double dw = du + (at(std::size_t(w)) - at(std::size_t(u))).norm();
        if (dw < d[std::size_t(w)] && dw < width) d[std::size_t(w)] = dw, queue.emplace(dw, w);
      }
    }
    // Each place rides with the frame at the median arc length of its outer edge.
    std::vector<char> done(n, 0);
    for (std::size_t start = 0; start < n; ++start) {
      if (!std::isfinite(d[start]) || done[start]) continue;
      std::vector<int> members{int(start)};
      done[start] = 1;
      for (std::size_t i = 0; i < members.size(); ++i)
        for (int w : next[std::size_t(members[i])])
          if (std::isfinite(d[std::size_t(w)]) && !done[std::size_t(w)])
            done[std::size_t(w)] = 1, members.push_back(w);
      std::vector<double> around, all;
      for (int u : members) {
        const double su = map.source().local(at(std::size_t(u))).x();
        all.push_back(su);
        if (d[std::size_t(u)] >= 0.75 * width) around.push_back(su);
      }
      std::vector<double>& pick = around.empty() ? all : around;
      std::nth_element(pick.begin(), pick.begin() + std::ptrdiff_t(pick.size() / 2), pick.end());
      const double s = std::clamp(pick[pick.size() / 2], 0.0, map.source().length());
      for (int u : members) {
        // Wholly rigid where it folds, blended out (smoothly) over the width around.
        const double t = 1.0 - d[std::size_t(u)] / width;
        const double weight = t * t * (3 - 2 * t);
        for (int v : copies[std::size_t(u)]) {
          Anchor& a = anchors[std::size_t(v)];
          if (!a.swept() && a.weight >= 1) continue;  // already rigid (a component, a branch)
          if (a.swept() || weight > a.weight) a = Anchor{s, weight};
        }
        carried[std::size_t(u)] = 1;
      }
    }
  }
  std::size_t count = 0;
  for (std::size_t u = 0; u < n; ++u) count += carried[u] ? copies[u].size() : 0;
  return count;
}

bool split_long_edges(TriangleMesh& mesh, double max_length, std::size_t max_triangles,
                      const std::function<double(const Vec3&, const Vec3&)>& length,
                      std::vector<std::array<int, 2>>* parents) {
  if (!(max_length > 0) || !std::isfinite(max_length)) return true;
  auto too_long = [&](const Vec3& a, const Vec3& b) {
    return length ? length(a, b) > max_length : (a - b).squaredNorm() > max_length * max_length;
  };
  for (int pass = 0; pass < 30; ++pass) {
    // The edges to split, each with its midpoint vertex.
    std::map<std::pair<int, int>, int> mid;
    auto key = [](int a, int b) { return std::make_pair(std::min(a, b), std::max(a, b)); };
    for (const auto& t : mesh.triangles)
      for (int k = 0; k < 3; ++k) {
        const int a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
        if (!mid.count(key(a, b)) && too_long(mesh.positions[std::size_t(a)], mesh.positions[std::size_t(b)]))
          mid.emplace(key(a, b), -1);
      }
    if (mid.empty()) return true;
    if (mesh.triangles.size() + 3 * mid.size() > max_triangles) return false;
    auto lerp = [](auto& v, std::size_t a, std::size_t b) {
      if (!v.empty()) v.push_back(0.5 * (v[a] + v[b]));
    };
    for (auto& [edge, index] : mid) {
      const auto a = std::size_t(edge.first), b = std::size_t(edge.second);
      index = int(mesh.positions.size());
      if (parents) parents->push_back({int(a), int(b)});
      mesh.positions.push_back(0.5 * (mesh.positions[a] + mesh.positions[b]));
      if (!mesh.normals.empty()) {
        const Vec3 n = mesh.normals[a] + mesh.normals[b];
        mesh.normals.push_back(n.norm() > 0 ? Vec3(n.normalized()) : mesh.normals[a]);
      }
      lerp(mesh.uvs, a, b);
      for (auto& uv : mesh.more_uvs) lerp(uv, a, b);
      if (!mesh.colors.empty()) {
        const Color &x = mesh.colors[a], &y = mesh.colors[b];
        mesh.colors.push_back({(x.r + y.r) / 2, (x.g + y.g) / 2, (x.b + y.b) / 2, (x.a + y.a) / 2});
      }
    }
    std::vector<std::array<int, 3>> next;
    next.reserve(mesh.triangles.size() * 2);
    for (const auto& t : mesh.triangles) {
      std::array<int, 3> m{};
      int count = 0;
      for (int k = 0; k < 3; ++k) {
        const auto it = mid.find(key(t[std::size_t(k)], t[std::size_t((k + 1) % 3)]));
        m[std::size_t(k)] = it == mid.end() ? -1 : it->second;  // the midpoint of edge k -> k+1
        count += it != mid.end();
      }
      if (count == 0) {
        next.push_back(t);
        continue;
      }
      if (count == 3) {
        next.push_back({t[0], m[0], m[2]});
        next.push_back({m[0], t[1], m[1]});
        next.push_back({m[2], m[1], t[2]});
        next.push_back({m[0], m[1], m[2]});
        continue;
      }
      // Rotate so that edge 0 -> 1 is split (and, with two, edge 1 -> 2 as well, or 2 -> 0).
      int r = 0;
      while (m[std::size_t(r)] < 0 || (count == 2 && m[std::size_t((r + 1) % 3)] < 0)) ++r;
      const int a = t[std::size_t(r)], b = t[std::size_t((r + 1) % 3)], c = t[std::size_t((r + 2) % 3)];
      const int ab = m[std::size_t(r)], bc = m[std::size_t((r + 1) % 3)];
      if (count == 1) {
        next.push_back({a, ab, c});
        next.push_back({ab, b, c});
      } else {
        next.push_back({ab, b, bc});
        next.push_back({a, ab, bc});
        next.push_back({a, bc, c});
      }
    }
    mesh.triangles = std::move(next);
  }
  return false;
}

}  // namespace serpentine
