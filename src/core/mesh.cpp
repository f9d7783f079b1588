// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/mesh.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <utility>

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include "serpentine/core/hash.h"

namespace serpentine {

Color srgb_to_linear(double r, double g, double b) {
  auto linear = [](double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); };
  return Color{linear(r), linear(g), linear(b), 1};
}

std::optional<Color> parse_hex_color(const std::string& text) {
  if (text.size() != 7 || text[0] != '#' ||
      text.find_first_not_of("0123456789abcdefABCDEF", 1) != std::string::npos)
    return std::nullopt;
  auto channel = [&](std::size_t i) { return std::stoi(text.substr(1 + 2 * i, 2), nullptr, 16) / 255.0; };
  return srgb_to_linear(channel(0), channel(1), channel(2));
}

const std::array<const char*, 6>& section_palette() {
  static const std::array<const char*, 6> palette{"#2a6f97", "#e07a5f", "#81b29a",
                                                  "#f2cc8f", "#6d597a", "#3d405b"};
  return palette;
}

namespace {

/// Appends `b` (for `nb` vertices) to `a` (for `na`), filling the side that lacks it with `fill`;
/// leaves both empty when neither has it.
template <class T>
void append_attribute(std::vector<T>& a, std::size_t na, const std::vector<T>& b, std::size_t nb,
                      const T& fill) {
  if (a.empty() && b.empty()) return;
  a.resize(na, fill);
  b.empty() ? a.resize(na + nb, fill) : (void)a.insert(a.end(), b.begin(), b.end());
}

}  // namespace

void TriangleMesh::append(const TriangleMesh& other) {
  const std::size_t na = positions.size(), nb = other.positions.size();
  const int base = int(na);
  append_attribute(normals, na, other.normals, nb, Vec3(0, 0, 1));
  append_attribute(uvs, na, other.uvs, nb, Vec2(0, 0));
  append_attribute(colors, na, other.colors, nb, Color{1, 1, 1, 1});
  more_uvs.resize(std::max(more_uvs.size(), other.more_uvs.size()));
  for (std::size_t k = 0; k < more_uvs.size(); ++k) {
    if (more_uvs[k].empty()) more_uvs[k].assign(na, Vec2(0, 0));
    append_attribute(more_uvs[k], na, k < other.more_uvs.size() ? other.more_uvs[k] : std::vector<Vec2>{}, nb,
                     Vec2(0, 0));
  }
  positions.insert(positions.end(), other.positions.begin(), other.positions.end());
  for (const auto& t : other.triangles) triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
}

TriangleMesh TriangleMesh::subset(const std::vector<int>& keep) const {
  TriangleMesh out;
  std::vector<int> index(positions.size(), -1);
  auto pick = [&](const auto& from, auto& to) {
    if (from.empty()) return;
    for (int v : keep) to.push_back(from[std::size_t(v)]);
  };
  for (std::size_t i = 0; i < keep.size(); ++i) index[std::size_t(keep[i])] = int(i);
  pick(positions, out.positions);
  pick(normals, out.normals);
  pick(uvs, out.uvs);
  pick(colors, out.colors);
  out.more_uvs.resize(more_uvs.size());
  for (std::size_t k = 0; k < more_uvs.size(); ++k) pick(more_uvs[k], out.more_uvs[k]);
  for (const auto& t : triangles) {
    const std::array<int, 3> u{index[std::size_t(t[0])], index[std::size_t(t[1])], index[std::size_t(t[2])]};
    if (u[0] >= 0 && u[1] >= 0 && u[2] >= 0) out.triangles.push_back(u);
  }
  return out;
}

/// Each position's root: the earliest position within `tol` before it, that one's root, or itself
/// when there is none. Positions are hashed on a grid of cells 256·tol wide, so the positions within
/// `tol` of one lie in its own cell or, where it is within `tol` of a cell's side, in the cell
/// beyond (3.5% of positions look beyond their own cell: with cells 32·tol wide a quarter did,
/// each a lookup in another bucket's table, out of the cache); each cell is a list threaded through
/// `next` in small open-addressing tables, one per bucket of positions (a std::map of vectors was
/// 42% of a million-vertex deformation).
std::vector<int> weld_roots(const std::vector<Vec3>& p, double tol) {
  using Cell = std::array<long long, 3>;
  constexpr double kCell = 256;  // cell width over tol
  const double inv = 1 / (kCell * tol);
  auto coordinate = [inv](double x) {  // tol 0 makes inv infinite, and 0 · inf a NaN
    const double c = x * inv;
    return std::isnan(c) ? 0.0 : std::clamp(c, -4e18, 4e18);
  };
  auto hash = [](const Cell& c) {  // the three coordinates spread by odd constants, then mixed once
    return mix64(std::uint64_t(c[0]) * 0x9e3779b97f4a7c15ULL ^ std::uint64_t(c[1]) * 0xc2b2ae3d27d4eb4fULL ^
                 std::uint64_t(c[2]));
  };
  // A position's cell, and where in it (0 to 1 along each axis).
  auto locate = [&](const Vec3& q, Cell& cell, std::array<double, 3>& at) {
    for (std::size_t a = 0; a < 3; ++a) {
      const double x = coordinate(q[Eigen::Index(a)]);
      cell[a] = static_cast<long long>(std::floor(x));
      at[a] = x - double(cell[a]);
    }
  };
  auto cell_of = [&](const Vec3& q) {
    Cell c;
    std::array<double, 3> at;
    locate(q, c, at);
    return c;
  };
  // The positions in buckets by the top bits of their cell's hash (about 4096 a bucket, in index
  // order within each), each position's coordinates moved with it; then one small open-addressing
  // table a bucket, built and searched bucket by bucket in parallel. A cell's positions all lie in
  // one bucket, and a position's own cell (the only one most positions look up) in its own, whose
  // table and positions are in the cache while it is worked on (one table for all the positions,
  // filled serially, took twice as long on a million; docs/deformation.md, "Benchmarks").
  const std::size_t n = p.size();
  int bits = 0;
  while (bits < 12 && (n >> bits) > 4096) ++bits;
  const std::size_t buckets = std::size_t(1) << bits;
  auto bucket_of = [bits](std::uint64_t h) {
    return bits == 0 ? std::size_t(0) : std::size_t(h >> (64 - bits));
  };
  // A counting sort by bucket in chunks: each chunk's count of each bucket, then where each chunk's
  // share of each bucket starts (buckets in order, chunks in order within a bucket). The cells'
  // hashes are found twice, not kept: an array of them was 8 MB of fresh pages a million.
  const std::size_t chunk = std::max<std::size_t>(std::size_t(1) << 16, n / 32 + 1);
  const std::size_t chunks = (n + chunk - 1) / chunk;
  std::vector<std::size_t> place(chunks * buckets, 0), first(buckets + 1, 0);
  tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
    for (std::size_t i = c * chunk; i < std::min(n, (c + 1) * chunk); ++i)
      ++place[c * buckets + bucket_of(hash(cell_of(p[i])))];
  });
  for (std::size_t b = 0, at = 0; b < buckets; ++b) {
    first[b] = at;
    for (std::size_t c = 0; c < chunks; ++c) at += std::exchange(place[c * buckets + b], at);
    first[b + 1] = at;
  }
  std::vector<int> order(n);    // the position at each sorted place
  std::vector<Vec3> sorted(n);  // its coordinates
  tbb::parallel_for(std::size_t(0), chunks, [&](std::size_t c) {
    for (std::size_t i = c * chunk; i < std::min(n, (c + 1) * chunk); ++i) {
      const std::size_t k = place[c * buckets + bucket_of(hash(cell_of(p[i])))]++;
      order[k] = int(i), sorted[k] = p[i];
    }
  });
  // A slot holds its cell's latest sorted place and 32 bits of the cell's hash (not the bits that
  // pick the bucket or the slot): the cell itself is that position's, read only when the bits agree.
  struct Slot {
    std::uint32_t tag = 0;
    int head = -1;  ///< the latest sorted place in the cell; -1: an empty slot
  };
  std::vector<std::size_t> table_first(buckets + 1, 0);
  for (std::size_t b = 0; b < buckets; ++b) {
    std::size_t size = 16;
    while (size < 2 * (first[b + 1] - first[b])) size *= 2;
    table_first[b + 1] = table_first[b] + size;
  }
  std::vector<Slot> table(table_first[buckets]);
  auto tag_of = [](std::uint64_t h) { return std::uint32_t(h >> 20); };
  auto find = [&](const Cell& c, std::uint64_t h) -> Slot& {  // the cell's slot, or the empty one
    const std::size_t b = bucket_of(h), base = table_first[b], mask = table_first[b + 1] - base - 1;
    for (std::size_t i = h & mask;; i = (i + 1) & mask)
      if (Slot& t = table[base + i];
          t.head < 0 || (t.tag == tag_of(h) && cell_of(sorted[std::size_t(t.head)]) == c))
        return t;
  };
  // Each cell a list threaded through `next`, latest first.
  std::vector<int> next(n, -1), earliest(n, -1);
  tbb::parallel_for(std::size_t(0), buckets, [&](std::size_t b) {
    for (std::size_t k = first[b]; k < first[b + 1]; ++k) {
      const Cell c = cell_of(sorted[k]);
      const std::uint64_t h = hash(c);
      Slot& slot = find(c, h);
      slot.tag = tag_of(h);
      next[k] = slot.head;
      slot.head = int(k);
    }
  });
  // Each position's earliest neighbour among those before it: in its own cell, the rest of its
  // list (the cell's earlier positions, no lookup); in the cells beyond the sides it lies within
  // the tolerance of (with room for rounding), their lists through the tables.
  tbb::parallel_for(std::size_t(0), buckets, [&](std::size_t b) {
    for (std::size_t k = first[b]; k < first[b + 1]; ++k) {
      const Vec3& q = sorted[k];
      const int i = order[k];
      int best = -1;
      auto walk = [&](int j) {  // a cell's list from j on: its earliest within tol before i
        for (; j >= 0; j = next[std::size_t(j)])
          if (const int o = order[std::size_t(j)];
              o < i && (best < 0 || o < best) && (sorted[std::size_t(j)] - q).norm() <= tol)
            best = o;
      };
      walk(next[k]);
      Cell own, lo, hi;
      std::array<double, 3> at;
      locate(q, own, at);
      lo = hi = own;
      bool beyond = false;
      for (std::size_t a = 0; a < 3; ++a) {
        if (at[a] <= 1.5 / kCell) --lo[a], beyond = true;
        if (at[a] >= 1 - 1.5 / kCell) ++hi[a], beyond = true;
      }
      Cell cell;
      if (beyond)
        for (cell[0] = lo[0]; cell[0] <= hi[0]; ++cell[0])
          for (cell[1] = lo[1]; cell[1] <= hi[1]; ++cell[1])
            for (cell[2] = lo[2]; cell[2] <= hi[2]; ++cell[2])
              if (cell != own) walk(find(cell, hash(cell)).head);
      earliest[std::size_t(i)] = best;
    }
  });
  // The roots in place of the earliest neighbours (each earliest one is before, a root already).
  for (std::size_t i = 0; i < n; ++i)
    earliest[i] = earliest[i] >= 0 ? earliest[std::size_t(earliest[i])] : int(i);
  return earliest;
}

namespace {

/// Welded vertex ids: 0, 1, ... by each root's first appearance.
std::vector<int> weld(const std::vector<Vec3>& p, double tol) {
  std::vector<int> id = weld_roots(p, tol);
  int count = 0;
  for (std::size_t i = 0; i < id.size(); ++i)
    id[i] = std::size_t(id[i]) == i ? count++ : id[std::size_t(id[i])];
  return id;
}

}  // namespace

MeshTopology inspect_topology(const TriangleMesh& mesh, double tol) {
  MeshTopology t;
  const std::vector<int> id = weld(mesh.positions, tol);
  for (int v : id) t.vertices = std::max(t.vertices, v + 1);
  // Every edge each triangle traverses, as its smaller end, its larger end and whether it runs
  // from the larger (a 63-bit key), sorted in parallel: an undirected edge's traversals then lie
  // together, those from the smaller end first. (A std::map of edges took a sixth of meshing a
  // CT's label; docs/volumes.md, "Measured".)
  constexpr std::uint64_t kNone = ~std::uint64_t(0);  // a triangle with a repeated corner: no edges
  const std::size_t n = mesh.triangles.size();
  std::vector<std::uint64_t> half(3 * n);
  std::vector<char> kind(n);  // 0: a triangle; 1: of zero area, edges kept; 2: a repeated corner
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& range) {
    for (std::size_t f = range.begin(); f != range.end(); ++f) {
      const auto& tri = mesh.triangles[f];
      const std::array<int, 3> w{id[std::size_t(tri[0])], id[std::size_t(tri[1])], id[std::size_t(tri[2])]};
      // A triangle with a repeated corner has no edges; one with three corners on a line (level
      // sets' slivers) still joins its neighbours, so it is counted as degenerate but keeps its
      // edges: a surface closed but for its zero-area triangles is not reported as having holes.
      if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) {
        kind[f] = 2;
        half[3 * f] = half[3 * f + 1] = half[3 * f + 2] = kNone;
        continue;
      }
      const Vec3 &a = mesh.positions[std::size_t(tri[0])], &b = mesh.positions[std::size_t(tri[1])],
                 &c = mesh.positions[std::size_t(tri[2])];
      kind[f] = (b - a).cross(c - a).norm() == 0 ? 1 : 0;
      for (std::size_t k = 0; k < 3; ++k) {
        const auto u = std::uint64_t(w[k]), v = std::uint64_t(w[(k + 1) % 3]);
        half[3 * f + k] = std::min(u, v) << 32 | std::max(u, v) << 1 | std::uint64_t(u > v);
      }
    }
  });
  for (char k : kind) {
    t.degenerate_triangles += k != 0;
    t.faces += k != 2;
  }
  tbb::parallel_sort(half.begin(), half.end());
  for (std::size_t i = 0; i < half.size() && half[i] != kNone;) {
    std::size_t j = i, forward = 0;  // forward: traversals from the smaller end
    for (; j < half.size() && half[j] >> 1 == half[i] >> 1; ++j) forward += (half[j] & 1) == 0;
    const std::size_t uses = j - i;
    ++t.edges;
    if (uses == 1)
      ++t.boundary_edges;
    else if (uses > 2)
      ++t.non_manifold_edges;
    else if (forward != 1)
      ++t.inconsistent_edges;
    i = j;
  }
  return t;
}

std::vector<int> weld_by_position(const TriangleMesh& mesh, double tolerance) {
  return weld(mesh.positions, tolerance);
}

TriangleMesh welded(const TriangleMesh& mesh, double tolerance) {
  const std::vector<int> id = weld(mesh.positions, tolerance);
  TriangleMesh out;
  for (std::size_t i = 0; i < id.size(); ++i)
    if (std::size_t(id[i]) == out.positions.size()) out.positions.push_back(mesh.positions[i]);
  for (const auto& t : mesh.triangles) {
    const std::array<int, 3> w{id[std::size_t(t[0])], id[std::size_t(t[1])], id[std::size_t(t[2])]};
    if (w[0] != w[1] && w[1] != w[2] && w[0] != w[2]) out.triangles.push_back(w);
  }
  return out;
}

std::pair<std::vector<int>, int> connected_components(const TriangleMesh& mesh, double tolerance) {
  const std::vector<int> id = weld(mesh.positions, tolerance);
  int n = 0;
  for (int v : id) n = std::max(n, v + 1);
  std::vector<int> parent(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) parent[std::size_t(i)] = i;
  auto find = [&](int v) {
    while (parent[std::size_t(v)] != v)
      v = parent[std::size_t(v)] = parent[std::size_t(parent[std::size_t(v)])];
    return v;
  };
  for (const auto& t : mesh.triangles)
    for (int k = 1; k < 3; ++k) {
      const int a = find(id[std::size_t(t[0])]), b = find(id[std::size_t(t[std::size_t(k)])]);
      if (a != b) parent[std::size_t(std::max(a, b))] = std::min(a, b);
    }
  // Number the roots by decreasing triangle count (ties: first appearance).
  std::map<int, std::size_t> triangles;
  for (const auto& t : mesh.triangles) ++triangles[find(id[std::size_t(t[0])])];
  for (int v = 0; v < n; ++v) triangles.emplace(find(v), 0);  // vertices without triangles
  std::vector<std::pair<int, std::size_t>> roots(triangles.begin(), triangles.end());
  std::stable_sort(roots.begin(), roots.end(),
                   [](const auto& a, const auto& b) { return a.second > b.second; });
  std::map<int, int> number;
  for (std::size_t i = 0; i < roots.size(); ++i) number[roots[i].first] = int(i);
  std::vector<int> out(id.size());
  for (std::size_t i = 0; i < id.size(); ++i) out[i] = number[find(id[i])];
  return {out, int(roots.size())};
}

double surface_area(const TriangleMesh& mesh) {
  double a = 0;
  for (const auto& t : mesh.triangles) {
    const Vec3& p = mesh.positions[std::size_t(t[0])];
    a += (mesh.positions[std::size_t(t[1])] - p).cross(mesh.positions[std::size_t(t[2])] - p).norm();
  }
  return a / 2;
}

double signed_volume(const TriangleMesh& mesh) {
  double v = 0;
  for (const auto& tri : mesh.triangles)
    v += mesh.positions[std::size_t(tri[0])].dot(
        mesh.positions[std::size_t(tri[1])].cross(mesh.positions[std::size_t(tri[2])]));
  return v / 6;
}

std::pair<Vec3, Vec3> bounds(const TriangleMesh& mesh) {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Vec3& p : mesh.positions) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  return {lo, hi};
}

}  // namespace serpentine

#include "serpentine/core/assembly.h"

namespace serpentine {

std::size_t Assembly::triangle_count() const {
  std::size_t n = 0;
  for (const Part& p : parts) n += p.mesh.triangles.size();
  return n;
}

std::pair<Vec3, Vec3> Assembly::bounds() const {
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  for (const Part& p : parts) {
    const auto [a, b] = serpentine::bounds(p.mesh);
    lo = lo.cwiseMin(a), hi = hi.cwiseMax(b);
  }
  return {lo, hi};
}

std::size_t Assembly::vertex_count() const {
  std::size_t n = 0;
  for (const Part& p : parts) n += p.mesh.positions.size();
  return n;
}

void compute_vertex_normals(TriangleMesh& mesh) {
  mesh.normals.assign(mesh.positions.size(), Vec3::Zero());
  for (const auto& t : mesh.triangles) {
    const Vec3& a = mesh.positions[std::size_t(t[0])];
    const Vec3 n = (mesh.positions[std::size_t(t[1])] - a).cross(mesh.positions[std::size_t(t[2])] - a);
    for (int v : t) mesh.normals[std::size_t(v)] += n;
  }
  for (Vec3& n : mesh.normals) n = n.norm() > 0 ? Vec3(n.normalized()) : Vec3(0, 0, 1);
}

}  // namespace serpentine

namespace serpentine {

int Assembly::add_texture(const Texture& texture) {
  for (std::size_t i = 0; i < textures.size(); ++i)
    if (textures[i].bytes.size() == texture.bytes.size() && textures[i].bytes == texture.bytes &&
        textures[i].mime_type == texture.mime_type)
      return int(i);
  textures.push_back(texture);
  return int(textures.size()) - 1;
}

void Assembly::add_part(Part part, const std::vector<Texture>& from) {
  for (TextureRef* t : part.material.textures())
    if (*t)
      t->texture = std::size_t(t->texture) < from.size() ? add_texture(from[std::size_t(t->texture)]) : -1;
  parts.push_back(std::move(part));
}

}  // namespace serpentine
