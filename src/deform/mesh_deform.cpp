// SPDX-License-Identifier: GPL-3.0-or-later
// The sweep deformation of mesh vertices, the normals of the result, the fold checks on it, and the
// edge splitting that lets a coarse mesh bend (docs/deformation.md).

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <queue>
#include <stdexcept>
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

/// Runs `visit(t, in)` for every triangle t with a corner in each part of the pool's range of
/// vertices, `in[k]` whether corner k is the part's, between `begin(lo, hi)` and `end(lo, hi)` on
/// the part's range: the vertices are split into ranges, one per part, and every part runs over all
/// triangles, so no two parts write to one vertex's value and each vertex's corners are visited in
/// triangle order, as a serial loop has them (deterministic). Triangles mostly join nearby vertex
/// indices, so little is done twice.
/// (The parts: as many as the pool has threads, at most 8; `end` is also told its part's number.)
std::size_t vertex_parts() {
  return std::clamp<std::size_t>(std::size_t(tbb::this_task_arena::max_concurrency()), 1, 8);
}

template <class Begin, class Visit, class End>
void by_vertex_ranges(const TriangleMesh& m, Begin begin, Visit visit, End end) {
  const std::size_t n = m.positions.size(), parts = vertex_parts();
  tbb::parallel_for(std::size_t(0), parts, [&](std::size_t part) {
    const auto lo = int(n * part / parts), hi = int(n * (part + 1) / parts);
    begin(lo, hi);
    for (const auto& t : m.triangles) {
      const std::array<bool, 3> in{t[0] >= lo && t[0] < hi, t[1] >= lo && t[1] < hi, t[2] >= lo && t[2] < hi};
      if (in[0] || in[1] || in[2]) visit(t, in);
    }
    end(lo, hi, part);
  });
}

/// The vertices whose normals are summed with others' (docs/deformation.md, "On mesh vertices"):
/// the copies at one position of a vertex whose triangles do not close around it, as a UV seam, a
/// hard edge or a flat-shaded cap leave them (an index fan that closes has no other copy to share
/// its normal with). Grouped, each group's members in index order, with their input normals.
struct Seams {
  std::vector<int> vertex;         ///< the groups' members, group after group
  std::vector<std::size_t> first;  ///< where each group starts in `vertex`, and the end
  std::vector<Vec3> normal;        ///< each member's input normal, unit; empty when the input has none
};

/// The vertices of `m` whose triangles do not close around them, in order. At a corner v of
/// triangle (v, a, b), a comes after v and b before; around a closed, consistently wound fan every
/// neighbour comes once after and once before, so the sums over v's corners of a - b and of
/// a² - b² are zero. One open fan leaves first - last, never zero (indices are under 2^31: the
/// difference is not a multiple of 2^32); two open fans leave both sums zero only where they join
/// end to end, into a closed fan (the squares summed in 64 bits, where a nonzero sum of two, under
/// 2^63, does not wrap to zero); more at one vertex (a non-manifold one) could cancel by chance.
/// One pass over the triangles, each part collecting its own range: welding every position
/// instead was a fifth of a million-vertex deformation.
std::vector<int> open_vertices(const TriangleMesh& m) {
  // Both sums, wrapped: a - b in 32 bits, a² - b² in 64 (16 bytes a vertex).
  struct Sums {
    std::uint32_t difference = 0;
    std::uint64_t squares = 0;
  };
  std::vector<Sums> sum(m.positions.size());
  std::vector<std::vector<int>> open(vertex_parts());
  by_vertex_ranges(
      m, [&](int lo, int hi) { std::fill(sum.begin() + lo, sum.begin() + hi, Sums{}); },
      [&](const std::array<int, 3>& t, const std::array<bool, 3>& in) {
        for (std::size_t k = 0; k < 3; ++k)
          if (in[k]) {
            const auto a = std::uint64_t(std::uint32_t(t[(k + 1) % 3]));
            const auto b = std::uint64_t(std::uint32_t(t[(k + 2) % 3]));
            Sums& s = sum[std::size_t(t[k])];
            s.difference += std::uint32_t(a - b), s.squares += a * a - b * b;
          }
      },
      [&](int lo, int hi, std::size_t part) {
        for (int v = lo; v < hi; ++v)
          if (sum[std::size_t(v)].difference != 0 || sum[std::size_t(v)].squares != 0)
            open[part].push_back(v);
      });
  std::vector<int> all;
  for (const auto& o : open) all.insert(all.end(), o.begin(), o.end());
  return all;
}

Seams find_seams(const TriangleMesh& m) {
  const std::vector<int> open = open_vertices(m);
  std::vector<Vec3> at(open.size());
  for (std::size_t i = 0; i < open.size(); ++i) at[i] = m.positions[std::size_t(open[i])];
  const std::vector<int> root = weld_roots(at);  // among the open vertices, in their order
  // The welded ones as (root, member) by root: each group's members in order, root first.
  std::vector<std::pair<int, int>> welded;
  for (std::size_t i = 0; i < root.size(); ++i)
    if (std::size_t(root[i]) != i) welded.emplace_back(root[i], int(i));
  std::sort(welded.begin(), welded.end());
  Seams seams;
  for (std::size_t a = 0; a < welded.size();) {
    seams.first.push_back(seams.vertex.size());
    seams.vertex.push_back(open[std::size_t(welded[a].first)]);
    std::size_t b = a;
    for (; b < welded.size() && welded[b].first == welded[a].first; ++b)
      seams.vertex.push_back(open[std::size_t(welded[b].second)]);
    a = b;
  }
  seams.first.push_back(seams.vertex.size());
  if (m.normals.size() == m.positions.size())
    for (int v : seams.vertex) seams.normal.push_back(m.normals[std::size_t(v)].normalized());
  return seams;
}

/// Normals of `out` from its faces, summed over each seam group's members whose input normals
/// agree: across UV seams, not across hard edges. The sums are made in `out.normals` itself, each
/// part of the pool zeroing its range first and normalizing it after (the seams' members after
/// their merge): no serial fill and no second pass over the normals.
void seam_aware_normals(const Seams& seams, TriangleMesh& out) {
  if (out.normals.size() != out.positions.size()) {
    out.normals.clear();
    out.normals.resize(out.positions.size());  // unset (Eigen's vectors): each part zeroes its own
  }
  std::vector<int> members = seams.vertex;
  std::sort(members.begin(), members.end());
  auto unit = [](Vec3& n) { n = n.norm() > 0 ? Vec3(n.normalized()) : Vec3(0, 0, 1); };
  by_vertex_ranges(
      out,
      [&](int lo, int hi) { std::fill(out.normals.begin() + lo, out.normals.begin() + hi, Vec3::Zero()); },
      [&](const std::array<int, 3>& t, const std::array<bool, 3>& in) {
        const Vec3 normal = face_normal(out, t);
        for (std::size_t k = 0; k < 3; ++k)
          if (in[k]) out.normals[std::size_t(t[k])] += normal;
      },
      [&](int lo, int hi, std::size_t) {
        auto member = std::lower_bound(members.begin(), members.end(), lo);
        for (int v = lo; v < hi; ++v)
          if (member != members.end() && *member == v)
            ++member;  // summed with its group below
          else
            unit(out.normals[std::size_t(v)]);
      });
  std::vector<Vec3> merged(seams.vertex.size(), Vec3::Zero());  // each member's summed normal
  for (std::size_t g = 0; g + 1 < seams.first.size(); ++g)
    for (std::size_t i = seams.first[g]; i < seams.first[g + 1]; ++i)
      for (std::size_t j = seams.first[g]; j < seams.first[g + 1]; ++j)
        if (i == j || seams.normal.empty() || seams.normal[i].dot(seams.normal[j]) > 0.999)
          merged[i] += out.normals[std::size_t(seams.vertex[j])];
  for (std::size_t i = 0; i < merged.size(); ++i) unit(out.normals[std::size_t(seams.vertex[i])] = merged[i]);
}

/// `to[v]` = carry(map, from[v], anchors[v] or swept), in parallel; `to` may be `from`.
void carry_all(const SweepMap& map, const std::vector<Vec3>& from, const std::vector<Anchor>& anchors,
               std::vector<Vec3>& to) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, from.size(), 1024), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      to[v] = carry(map, from[v], v < anchors.size() ? anchors[v] : Anchor{});
  });
}

/// An edge is torn when its ends lie this many times farther apart along the skeleton than in
/// space (the arc length changes that fast only three quarters of the way to a bend's centre).
constexpr double kTearRatio = 4;

}  // namespace

Vec3 carry(const SweepMap& map, const Vec3& p, const Anchor& anchor) {
  if (anchor.swept()) return map.forward(p);
  if (anchor.rigid()) return map.rigid(p, anchor.s);
  // Between: rigidly with the frame part of the way from the point's own (where the rigid motion
  // is the sweep) to the anchor's. A mean of the two positions instead would draw the surface out
  // into sheets where they lie far apart along a bent curve.
  return map.rigid(p, anchor.arc(map.source().local(p).x()));
}

TriangleMesh deform_vertices(const TriangleMesh& mesh, const SweepMap& map,
                             const std::vector<Anchor>& anchors) {
  // Everything but the positions and normals as it was; those two written once each, in parallel
  // (copied first and then overwritten, their page faults were a fifth of the time).
  static_assert(sizeof(TriangleMesh) == 6 * sizeof(std::vector<Vec3>),
                "a new TriangleMesh attribute: copy it below");
  TriangleMesh out;
  out.uvs = mesh.uvs;
  out.more_uvs = mesh.more_uvs;
  out.colors = mesh.colors;
  out.triangles = mesh.triangles;
  out.positions.resize(mesh.positions.size());  // each written below (Eigen's vectors start unset)
  carry_all(map, mesh.positions, anchors, out.positions);
  seam_aware_normals(find_seams(mesh), out);
  return out;
}

TriangleMesh deform_vertices(TriangleMesh&& mesh, const SweepMap& map, const std::vector<Anchor>& anchors) {
  const Seams seams = find_seams(mesh);  // before the positions and normals are overwritten
  carry_all(map, mesh.positions, anchors, mesh.positions);
  seam_aware_normals(seams, mesh);
  return std::move(mesh);
}

std::vector<char> folding_vertices(const TriangleMesh& mesh, const SweepMap& map,
                                   const std::vector<Anchor>& anchors) {
  const auto [lo, hi] = bounds(mesh);
  const double h = 1e-5 * std::max((hi - lo).norm(), 1e-9);  // the difference step
  std::vector<char> folds(mesh.positions.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, folds.size(), 256), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const Anchor a = v < anchors.size() ? anchors[v] : Anchor{};
      if (a.rigid()) continue;  // a rigid motion never folds
      const Vec3& p = mesh.positions[v];
      const Vec3 f = carry(map, p, a);
      Eigen::Matrix3d j;
      for (int k = 0; k < 3; ++k) j.col(k) = (carry(map, p + h * Vec3::Unit(k), a) - f) / h;
      folds[v] = j.determinant() <= 0;
    }
  });
  // Tears: an edge between swept vertices whose ends lie much farther apart along the skeleton than
  // they are in space. The nearest skeleton point jumps between them (a place about as near to two
  // stretches of the skeleton), and the triangle would be drawn out into a sheet; nowhere near a
  // jump, the arc length changes by at most 1 / (1 - r·curvature) times the distance.
  std::vector<double> at(mesh.positions.size(), 0);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, at.size(), 1024), [&](const auto& range) {
    for (std::size_t v = range.begin(); v != range.end(); ++v)
      at[v] = map.source().local(mesh.positions[v]).x();
  });
  auto swept = [&](int v) { return std::size_t(v) >= anchors.size() || anchors[std::size_t(v)].swept(); };
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3; ++k) {
      const int a = t[std::size_t(k)], b = t[std::size_t((k + 1) % 3)];
      if (!swept(a) || !swept(b)) continue;
      const double gap = (mesh.positions[std::size_t(a)] - mesh.positions[std::size_t(b)]).norm();
      if (std::abs(at[std::size_t(a)] - at[std::size_t(b)]) > kTearRatio * gap + 1e-9)
        folds[std::size_t(a)] = folds[std::size_t(b)] = 1;
    }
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
  std::vector<char> folds = folding_vertices(mesh, map, anchors);
  if (std::find(folds.begin(), folds.end(), 1) == folds.end()) return 0;  // the usual case: nothing to do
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
    if (round > 0) folds = folding_vertices(mesh, map, anchors);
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
          if (a.rigid()) continue;  // already rigid (a component, a branch)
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

bool slice_along(TriangleMesh& mesh, std::vector<double>& at, double spacing, std::size_t max_triangles,
                 std::vector<Slice>* made) {
  if (at.size() != mesh.positions.size())
    throw std::invalid_argument("slice_along: one arc length per vertex");
  if (!(spacing > 0) || !std::isfinite(spacing) || mesh.triangles.empty()) return true;
  // A mesh whose every edge is shorter along the skeleton than the spacing already bends: cut, it
  // would only gain a triangle or two wherever a level crosses one.
  bool coarse = false;
  for (const auto& t : mesh.triangles)
    for (int k = 0; k < 3 && !coarse; ++k)
      coarse = std::abs(at[std::size_t(t[std::size_t(k)])] - at[std::size_t(t[std::size_t((k + 1) % 3)])]) >
               spacing;
  if (!coarse) return true;
  // The levels strictly inside (x, y): k·h for k in [first, last].
  auto levels = [](double x, double y, double h) {
    return std::make_pair(std::floor(std::min(x, y) / h) + 1, std::ceil(std::max(x, y) / h) - 1);
  };
  // Coarser while the slices would pass the budget: every level a triangle crosses adds about
  // two triangles.
  bool fine = true;
  for (;; spacing *= 2) {
    double count = 0;
    for (const auto& t : mesh.triangles) {
      const double x = std::min({at[std::size_t(t[0])], at[std::size_t(t[1])], at[std::size_t(t[2])]});
      const double y = std::max({at[std::size_t(t[0])], at[std::size_t(t[1])], at[std::size_t(t[2])]});
      const auto [first, last] = levels(x, y, spacing);
      count += 1 + 2 * std::max(0.0, last - first + 1);
    }
    if (count <= double(max_triangles)) break;
    fine = false;
  }
  // The point where edge a -> b crosses level k, made once per edge and level (a seam's two copies
  // of an edge make theirs from the same positions, so the seam stays closed).
  std::map<std::tuple<int, int, long long>, int> crossing;
  auto cross = [&](int a, int b, long long k) {
    if (a > b) std::swap(a, b);
    const auto [it, fresh] = crossing.try_emplace({a, b, k}, -1);
    if (!fresh) return it->second;
    const auto i = std::size_t(a), j = std::size_t(b);
    const double t = (double(k) * spacing - at[i]) / (at[j] - at[i]);
    auto lerp = [&](auto& values) {
      if (!values.empty()) values.push_back((1 - t) * values[i] + t * values[j]);
    };
    it->second = int(mesh.positions.size());
    lerp(mesh.positions);
    if (!mesh.normals.empty()) {
      const Vec3 n = (1 - t) * mesh.normals[i] + t * mesh.normals[j];
      mesh.normals.push_back(n.norm() > 0 ? Vec3(n.normalized()) : mesh.normals[i]);
    }
    lerp(mesh.uvs);
    for (auto& uv : mesh.more_uvs) lerp(uv);
    if (!mesh.colors.empty()) {
      const Color &x = mesh.colors[i], &y = mesh.colors[j];
      mesh.colors.push_back({(1 - t) * x.r + t * y.r, (1 - t) * x.g + t * y.g, (1 - t) * x.b + t * y.b,
                             (1 - t) * x.a + t * y.a});
    }
    at.push_back(double(k) * spacing);
    if (made) made->push_back({a, b, t});
    return it->second;
  };
  std::vector<std::array<int, 3>> out;
  out.reserve(mesh.triangles.size() * 2);
  const std::vector<std::array<int, 3>> triangles = std::move(mesh.triangles);
  for (const auto& t : triangles) {
    // The triangle's boundary in its winding: each corner, then where its edge crosses the levels.
    std::vector<int> ring;
    for (int e = 0; e < 3; ++e) {
      const int a = t[std::size_t(e)], b = t[std::size_t((e + 1) % 3)];
      ring.push_back(a);
      const double sa = at[std::size_t(a)], sb = at[std::size_t(b)];
      const auto [first, last] = levels(sa, sb, spacing);
      if (first > last) continue;
      if (sa < sb)
        for (double k = first; k <= last; ++k) ring.push_back(cross(a, b, static_cast<long long>(k)));
      else
        for (double k = last; k >= first; --k) ring.push_back(cross(a, b, static_cast<long long>(k)));
    }
    if (ring.size() == 3) {
      out.push_back(t);
      continue;
    }
    // Each band between two levels is the convex polygon of the boundary points inside it, in
    // the boundary's order: triangulated as a fan.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (int v : ring) lo = std::min(lo, at[std::size_t(v)]), hi = std::max(hi, at[std::size_t(v)]);
    std::vector<double> cuts{lo};
    for (double k = std::floor(lo / spacing) + 1; k * spacing < hi; ++k) cuts.push_back(k * spacing);
    cuts.push_back(hi);
    for (std::size_t band = 0; band + 1 < cuts.size(); ++band) {
      std::vector<int> polygon;
      for (int v : ring)
        if (at[std::size_t(v)] >= cuts[band] && at[std::size_t(v)] <= cuts[band + 1]) polygon.push_back(v);
      for (std::size_t k = 1; k + 1 < polygon.size(); ++k)
        out.push_back({polygon[0], polygon[k], polygon[k + 1]});
    }
  }
  mesh.triangles = std::move(out);
  return fine;
}

}  // namespace serpentine
