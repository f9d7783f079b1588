// SPDX-License-Identifier: GPL-3.0-or-later
// A mask's surface straight from its voxels (docs/volumes.md, "Meshing a mask").
//
// Marching cubes on the mask's signs, with a case table made at start-up from one rule instead of
// a typed-in table: on every cube face, each run of inside corners is cut off by a segment from
// the edge where the face's boundary (counter-clockwise seen from outside) enters the run to the
// edge where it leaves it. Two inside corners on a face's diagonal are thus kept apart, so every
// face is decided alike by both cubes that share it and the surface is closed and 2-manifold; each
// cube's segments chain into loops, each loop cut into triangles whose inner edges never lie in a
// cube face.
//
// The work goes by rows, as VTK's flying edges does, on the mask held as bits: the rows' extents
// of inside voxels, then each slice's crossing edges (found 64 voxels at a time) counted and their
// vertices written in place, then each layer of cubes between two slices, visiting only cubes next
// to a crossing, its triangles counted and then written in place. Slices and layers run in
// parallel, each at its place in the mesh, so the mesh does not depend on the thread count.
#include "serpentine/volume/mask_mesh.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>
#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <type_traits>
#include <vector>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "serpentine/core/error.h"

namespace serpentine {
namespace {

// ---- the case table ----

// Corner c of a cube is (c & 1, c >> 1 & 1, c >> 2 & 1). Edge 4a + b runs along axis a; b packs
// the other two coordinates, the lower axis first.
int edge_between(int c1, int c2) {
  const int diff = c1 ^ c2;
  const int a = diff == 1 ? 0 : diff == 2 ? 1 : 2;
  const int x = c1 & 1, y = (c1 >> 1) & 1, z = (c1 >> 2) & 1;
  const int b = a == 0 ? (y | z << 1) : a == 1 ? (x | z << 1) : (x | y << 1);
  return 4 * a + b;
}

std::array<double, 3> edge_midpoint(int e) {
  const int a = e / 4, b = e % 4;
  std::array<double, 3> p{};
  p[std::size_t(a)] = 0.5;
  const int u = a == 0 ? 1 : 0, v = a == 2 ? 1 : 2;
  p[std::size_t(u)] = b & 1;
  p[std::size_t(v)] = b >> 1;
  return p;
}

// The two faces an edge lies on, as 2·axis + side.
std::array<int, 2> faces_of(int e) {
  const int a = e / 4, b = e % 4;
  const int u = a == 0 ? 1 : 0, v = a == 2 ? 1 : 2;
  return {2 * u + (b & 1), 2 * v + (b >> 1)};
}

bool share_face(int e1, int e2) {
  const auto f1 = faces_of(e1), f2 = faces_of(e2);
  return f1[0] == f2[0] || f1[0] == f2[1] || f1[1] == f2[0] || f1[1] == f2[1];
}

// Triangles of a loop whose inner edges never join two vertices of one cube face: such an edge
// would lie in the face, where the neighbouring cube may draw it too (four triangles on one edge).
// Ear clipping with backtracking; loops have at most 12 vertices, and this runs once per case.
bool triangulate(std::vector<int> loop, std::vector<std::array<int, 3>>& out) {
  if (loop.size() == 3) {
    out.push_back({loop[0], loop[1], loop[2]});
    return true;
  }
  const std::size_t n = loop.size();
  for (std::size_t i = 0; i < n; ++i) {
    const int prev = loop[(i + n - 1) % n], ear = loop[i], next = loop[(i + 1) % n];
    if (share_face(prev, next)) continue;
    std::vector<int> rest = loop;
    rest.erase(rest.begin() + std::ptrdiff_t(i));
    const std::size_t before = out.size();
    out.push_back({prev, ear, next});
    if (triangulate(rest, out)) return true;
    out.resize(before);
  }
  return false;
}

struct CaseTable {
  std::array<std::uint8_t, 256> count{};                                     // triangles of each case
  std::array<std::array<std::array<std::uint8_t, 3>, 12>, 256> triangles{};  // their edges
};

CaseTable make_case_table() {
  CaseTable table;
  for (int signs = 0; signs < 256; ++signs) {
    std::array<int, 12> next;
    next.fill(-1);
    for (int a = 0; a < 3; ++a)
      for (int side = 0; side < 2; ++side) {
        // The face's corners counter-clockwise seen from outside: (u, v) = (0,0) (1,0) (1,1) (0,1)
        // with u x v = +a, reversed on the face whose normal is -a.
        const int u = (a + 1) % 3, v = (a + 2) % 3;
        std::array<int, 4> cycle;
        const int uv[4][2] = {{0, 0}, {1, 0}, {1, 1}, {0, 1}};
        for (int n = 0; n < 4; ++n) {
          const int m = side ? n : 3 - n;
          cycle[std::size_t(n)] = side << a | uv[m][0] << u | uv[m][1] << v;
        }
        auto in = [&](int n) { return (signs >> cycle[std::size_t((n + 4) % 4)]) & 1; };
        for (int n = 0; n < 4; ++n) {
          if (in(n) || !in(n + 1)) continue;  // not where the boundary enters a run
          int m = n + 1;
          while (in(m + 1)) ++m;
          next[std::size_t(edge_between(cycle[std::size_t(n)], cycle[std::size_t((n + 1) % 4)]))] =
              edge_between(cycle[std::size_t(m % 4)], cycle[std::size_t((m + 1) % 4)]);
        }
      }
    std::array<bool, 12> seen{};
    for (int start = 0; start < 12; ++start) {
      if (next[std::size_t(start)] < 0 || seen[std::size_t(start)]) continue;
      std::vector<int> loop;
      for (int e = start; !seen[std::size_t(e)]; e = next[std::size_t(e)]) {
        if (e < 0) throw std::logic_error("mesh_mask: a face segment with no continuation");
        seen[std::size_t(e)] = true;
        loop.push_back(e);
      }
      std::vector<std::array<int, 3>> triangles;
      if (!triangulate(loop, triangles)) throw std::logic_error("mesh_mask: a loop with no triangulation");
      for (const auto& t : triangles)
        table.triangles[std::size_t(signs)][table.count[std::size_t(signs)]++] = {
            std::uint8_t(t[0]), std::uint8_t(t[1]), std::uint8_t(t[2])};
    }
  }
  // Wind the triangles counter-clockwise seen from outside: the one corner inside (case 1) must
  // lie behind its triangle.
  const auto& t = table.triangles[1][0];
  const auto p0 = edge_midpoint(t[0]), p1 = edge_midpoint(t[1]), p2 = edge_midpoint(t[2]);
  const Vec3 normal = (Vec3(p1[0], p1[1], p1[2]) - Vec3(p0[0], p0[1], p0[2]))
                          .cross(Vec3(p2[0], p2[1], p2[2]) - Vec3(p0[0], p0[1], p0[2]));
  if (normal.dot(Vec3(1, 1, 1)) < 0)
    for (auto& cases : table.triangles)
      for (auto& tri : cases) std::swap(tri[1], tri[2]);
  return table;
}

const CaseTable& case_table() {
  static const CaseTable table = make_case_table();
  return table;
}

// ---- the mask ----

// The inside voxels as bits over their bounding box, each row in 64-bit words, with `pad` zero
// voxels around the box (and a word more after each row, for the 64-voxel reads).
struct Bits {
  std::array<int, 3> n{0, 0, 0};   // voxels of the box
  std::array<int, 3> lo{0, 0, 0};  // the box's first voxel in the source grid
  int pad = 1;
  std::size_t row_words = 0;
  std::vector<std::uint64_t> words;
  std::vector<std::array<int, 2>> extent;  // each row's first and last inside voxel (first > last: none)

  const std::uint64_t* row(int j, int k) const {
    return words.data() +
           (std::size_t(k + pad) * std::size_t(n[1] + 2 * pad) + std::size_t(j + pad)) * row_words;
  }
  // The 64 bits of a row from bit `shift` of word `word` on.
  static std::uint64_t funnel(const std::uint64_t* row, unsigned word, unsigned shift) {
    return shift ? (row[word] >> shift) | (row[word + 1] << (64 - shift)) : row[word];
  }
  // 64 voxels of a row from voxel i on (i >= -pad), voxel i as bit 0.
  std::uint64_t run(const std::uint64_t* row, int i) const {
    const auto q = unsigned(i + pad);
    return funnel(row, q >> 6, q & 63);
  }
  std::array<int, 2> row_extent(int j, int k) const {
    if (j < 0 || k < 0 || j >= n[1] || k >= n[2]) return {1, 0};
    return extent[std::size_t(k) * std::size_t(n[1]) + std::size_t(j)];
  }
};

std::uint64_t load8(const std::uint8_t* p) {
  std::uint64_t w;
  std::memcpy(&w, p, 8);
  return w;
}

// The first and last voxel of a row at or above `threshold`; first > last when there is none.
// Bytes against 1 (a 0/1 or 0/255 mask) skip empty runs eight at a time.
template <class T, class U>
std::array<int, 2> source_extent(const T* row, int n, U threshold) {
  int first = 0, last = n - 1;
  if constexpr (std::is_same_v<T, std::uint8_t>)
    if (threshold == 1) {  // 32 bytes a step, then 8; from the end only down to the first
      auto zero32 = [&](int at) {
        return (load8(row + at) | load8(row + at + 8) | load8(row + at + 16) | load8(row + at + 24)) == 0;
      };
      while (first + 32 <= n && zero32(first)) first += 32;
      while (first + 8 <= n && load8(row + first) == 0) first += 8;
      while (last - 31 >= first && zero32(last - 31)) last -= 32;
      while (last - 7 >= first && load8(row + last - 7) == 0) last -= 8;
    }
  while (first <= last && !(row[first] >= threshold)) ++first;
  while (last >= first && !(row[last] >= threshold)) --last;
  return {first, last};
}

// The voxels at or above `threshold` as bits over their bounding box.
template <class T, class U>
Bits make_bits(const T* values, const std::array<int, 3>& dims, int pad, U threshold) {
  const std::size_t rows = std::size_t(dims[1]) * std::size_t(dims[2]);
  std::vector<std::array<int, 2>> extent(rows);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, rows, 256), [&](const auto& range) {
    for (std::size_t r = range.begin(); r != range.end(); ++r)
      extent[r] = source_extent(values + r * std::size_t(dims[0]), dims[0], threshold);
  });
  std::array<int, 3> lo{dims[0], dims[1], dims[2]}, hi{-1, -1, -1};
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j) {
      const auto e = extent[std::size_t(k) * std::size_t(dims[1]) + std::size_t(j)];
      if (e[0] > e[1]) continue;
      lo = {std::min(lo[0], e[0]), std::min(lo[1], j), std::min(lo[2], k)};
      hi = {std::max(hi[0], e[1]), std::max(hi[1], j), std::max(hi[2], k)};
    }
  Bits b;
  b.pad = pad;
  if (hi[0] < 0) return b;
  b.lo = lo;
  b.n = {hi[0] - lo[0] + 1, hi[1] - lo[1] + 1, hi[2] - lo[2] + 1};
  b.row_words = std::size_t(b.n[0] + 2 * pad + 2) / 64 + 2;
  b.words.assign(b.row_words * std::size_t(b.n[1] + 2 * pad) * std::size_t(b.n[2] + 2 * pad), 0);
  b.extent.assign(std::size_t(b.n[1]) * std::size_t(b.n[2]), {1, 0});
  tbb::parallel_for(0, b.n[2], [&](int k) {
    for (int j = 0; j < b.n[1]; ++j) {
      const std::size_t r = std::size_t(k + lo[2]) * std::size_t(dims[1]) + std::size_t(j + lo[1]);
      const auto e = extent[r];
      if (e[0] > e[1]) continue;
      auto* row = const_cast<std::uint64_t*>(b.row(j, k));
      const T* source = values + r * std::size_t(dims[0]) + lo[0];
      int i = e[0] - lo[0];
#if defined(__SSE2__)
      if constexpr (std::is_same_v<T, std::uint8_t>) {  // 16 bytes a step: v >= t where max(v, t) == v
        const __m128i t = _mm_set1_epi8(char(threshold));
        for (; i + 16 <= e[1] - lo[0] + 1; i += 16) {
          const __m128i v = _mm_loadu_si128(reinterpret_cast<const __m128i*>(source + i));
          const auto m = std::uint64_t(unsigned(_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_max_epu8(v, t), v))));
          const auto q = unsigned(i + pad), shift = q & 63;
          row[q >> 6] |= m << shift;
          if (shift > 48) row[(q >> 6) + 1] |= m >> (64 - shift);
        }
      }
#endif
      for (; i <= e[1] - lo[0]; ++i)
        if (source[i] >= threshold)
          row[unsigned(i + pad) >> 6] |= std::uint64_t(1) << (unsigned(i + pad) & 63);
      b.extent[std::size_t(k) * std::size_t(b.n[1]) + std::size_t(j)] = {e[0] - lo[0], e[1] - lo[0]};
    }
  });
  return b;
}

// Calls f(i) for each i in [from, to] where the bits word(i) gives (64 voxels from i on) are set.
template <class Word, class F>
void differences(int from, int to, const Word& word, const F& f) {
  for (int i = from; i <= to; i += 64) {
    std::uint64_t x = word(i);
    if (to - i < 63) x &= (std::uint64_t(1) << (to - i + 1)) - 1;
    for (; x; x &= x - 1) f(i + __builtin_ctzll(x));
  }
}

// The binomial filter of `passes` passes, (1 4 6 4 1)/16 each, along x as tables: the weight sum
// of each eight taps' set bits.
struct Smoothing {
  int radius = 0;
  std::vector<float> weight;                   // by offset + radius
  std::vector<std::array<float, 256>> chunks;  // by chunk, then the packed bits

  explicit Smoothing(int passes) : radius(2 * passes) {
    const int taps = 2 * radius + 1;
    weight.assign(std::size_t(taps), 0.0f);
    std::vector<double> c(std::size_t(taps), 0.0);
    c[0] = 1;
    for (int n = 1; n < taps; ++n)  // Pascal's row 4·passes
      for (int m = n; m > 0; --m) c[std::size_t(m)] += c[std::size_t(m - 1)];
    const double total = std::ldexp(1.0, 4 * passes);
    for (int n = 0; n < taps; ++n) weight[std::size_t(n)] = float(c[std::size_t(n)] / total);
    chunks.resize(std::size_t((taps + 7) / 8));
    for (std::size_t ch = 0; ch < chunks.size(); ++ch)
      for (unsigned bits = 0; bits < 256; ++bits) {
        float sum = 0;
        for (int t = 0; t < 8; ++t) {
          const int tap = int(ch) * 8 + t;
          if ((bits >> t & 1) && tap < taps) sum += weight[std::size_t(tap)];
        }
        chunks[ch][bits] = sum;
      }
  }

  // The smoothed mask at both ends of the edge from voxel (i, j, k) one step along `axis`. The two
  // ends share all but one row of their taps, so each row is read once (along x, one 64-voxel
  // read holds both ends' taps: at most 8 passes, 34 bits).
  std::array<float, 2> ends(const Bits& b, int i, int j, int k, int axis) const {
    // One pass, the default, with its five taps known to the compiler: the loops unrolled, one
    // table per row and, when the taps fit, one word (half the meshing's time before).
    return radius == 2 ? ends_of<5>(b, i, j, k, axis) : ends_of<0>(b, i, j, k, axis);
  }

  // `ends` for kTaps taps, 0 for any (2·radius + 1).
  template <int kTaps>
  std::array<float, 2> ends_of(const Bits& b, int i, int j, int k, int axis) const {
    const int taps = kTaps ? kTaps : 2 * radius + 1;
    const std::size_t tables = kTaps ? std::size_t(kTaps + 7) / 8 : chunks.size();
    // Every row's taps start at the same voxel, so at the same word and shift.
    const auto q = unsigned(i - radius + b.pad), word = q >> 6, shift = q & 63;
    const bool one_word = shift + unsigned(taps) + 1 <= 64;  // both ends' taps in row[word]
    auto bits = [&](const std::uint64_t* row) {
      return one_word ? row[word] >> shift : Bits::funnel(row, word, shift);
    };
    auto sum = [&](std::uint64_t x) {
      float out = 0;
      for (std::size_t ch = 0; ch < tables; ++ch) out += chunks[ch][(x >> (8 * ch)) & 0xff];
      return out;
    };
    const std::ptrdiff_t dy_stride = std::ptrdiff_t(b.row_words),
                         dz_stride = std::ptrdiff_t(b.row_words) * std::ptrdiff_t(b.n[1] + 2 * b.pad);
    const std::uint64_t* corner = b.row(j - radius, k - radius);  // the taps' first row
    std::array<float, 2> g{0, 0};
    if (axis == 0) {
      for (int dz = 0; dz < taps; ++dz)
        for (int dy = 0; dy < taps; ++dy) {
          const std::uint64_t x = bits(corner + dz * dz_stride + dy * dy_stride);
          const float w = weight[std::size_t(dy)] * weight[std::size_t(dz)];
          g[0] += w * sum(x), g[1] += w * sum(x >> 1);
        }
      return g;
    }
    // Along y or z: the taps' rows along the axis and one more, for each row across it.
    const std::ptrdiff_t along = axis == 1 ? dy_stride : dz_stride,
                         across = axis == 1 ? dz_stride : dy_stride;
    // Each entry is written before it is read (zeroing 34 floats a vertex was a tenth of the time).
    std::array<float, kTaps ? kTaps + 1 : 4 * kMaskMeshMaxSmoothing + 2> rows;  // the taps and one more
    for (int d = 0; d < taps; ++d) {
      for (int m = 0; m <= taps; ++m) rows[std::size_t(m)] = sum(bits(corner + d * across + m * along));
      float s0 = 0, s1 = 0;
      for (int m = 0; m < taps; ++m)
        s0 += weight[std::size_t(m)] * rows[std::size_t(m)],
            s1 += weight[std::size_t(m)] * rows[std::size_t(m + 1)];
      g[0] += weight[std::size_t(d)] * s0, g[1] += weight[std::size_t(d)] * s1;
    }
    return g;
  }
};

// The number of i in [from, to] where the bits word(i) gives (64 voxels from i on) are set.
template <class Word>
int count_differences(int from, int to, const Word& word) {
  int n = 0;
  for (int i = from; i <= to; i += 64) {
    std::uint64_t x = word(i);
    if (to - i < 63) x &= (std::uint64_t(1) << (to - i + 1)) - 1;
    n += __builtin_popcountll(x);
  }
  return n;
}

TriangleMesh mesh_bits(const Bits& b, const VolumeGeometry& geometry, const MaskMeshOptions& options) {
  TriangleMesh mesh;
  if (b.words.empty()) return mesh;
  const int n0 = b.n[0], n1 = b.n[1], n2 = b.n[2];
  const Smoothing smooth(options.smoothing);
  const Eigen::Matrix3d to_world = geometry.index_to_world_matrix();
  const Vec3 origin = geometry.index_to_world(Vec3(b.lo[0], b.lo[1], b.lo[2]));

  // Two passes each for the vertices and the triangles, as VTK's flying edges does: count, then
  // write once into the mesh (no per-slice vectors grown and copied; docs/volumes.md).
  //
  // Each slice's crossing edges: x and y edges within slice k, z edges from k to k + 1. Rows: x
  // edges of rows j = 0..n1-1, then y edges from row j to j + 1 for j = -1..n1-1, then z edges of
  // rows j = 0..n1-1. The mesh's vertices go slice by slice, row by row, along i.
  //
  // The edges of one row of slice k: calls f(i, j, axis) on each crossing edge of row `row`, or
  // returns their number when f is null.
  auto row_edges = [&](int k, int row, auto&& f) {
    // Where word(i) has bits set for i in [from, to]: counted, or each visited as the edge (i, j).
    auto crossings = [&](int from, int to, const auto& word, int j, int axis) {
      if constexpr (std::is_same_v<std::decay_t<decltype(f)>, std::nullptr_t>) {
        return count_differences(from, to, word);
      } else {
        differences(from, to, word, [&](int i) { f(i, j, axis); });
        return 0;
      }
    };
    auto between = [&](int j, int j1, int k1, int axis) {
      const auto e0 = b.row_extent(j, k), e1 = b.row_extent(j1, k1);
      const bool empty0 = e0[0] > e0[1], empty1 = e1[0] > e1[1];
      if (empty0 && empty1) return 0;
      const int from = empty0 ? e1[0] : empty1 ? e0[0] : std::min(e0[0], e1[0]);
      const int to = empty0 ? e1[1] : empty1 ? e0[1] : std::max(e0[1], e1[1]);
      const std::uint64_t *r0 = b.row(j, k), *r1 = b.row(j1, k1);
      return crossings(
          from, to, [&](int i) { return b.run(r0, i) ^ b.run(r1, i); }, j, axis);
    };
    if (row < n1) {  // x edges: where a row differs from itself one voxel on
      const auto e = b.row_extent(row, k);
      if (e[0] > e[1]) return 0;
      const std::uint64_t* r = b.row(row, k);
      return crossings(
          e[0] - 1, e[1], [&](int i) { return b.run(r, i) ^ b.run(r, i + 1); }, row, 0);
    }
    if (row < 2 * n1 + 1) return between(row - n1 - 1, row - n1, k, 1);  // y edges, j = -1..n1-1
    return between(row - 2 * n1 - 1, row - 2 * n1 - 1, k + 1, 2);        // z edges
  };
  // offset[(k + 1) * (rows + 1) + row]: the first vertex of each row of slice k, then one past the last.
  const int rows = 3 * n1 + 1;
  const std::size_t stride = std::size_t(rows) + 1;
  std::vector<int> offset(std::size_t(n2 + 1) * stride + 1, 0);
  tbb::parallel_for(-1, n2, [&](int k) {
    int* o = offset.data() + std::size_t(k + 1) * stride;
    for (int row = 0; row < rows; ++row) o[row + 1] = o[row] + row_edges(k, row, nullptr);
  });
  std::vector<std::size_t> first_vertex(std::size_t(n2) + 2, 0);  // by slice k + 1
  for (std::size_t s = 0; s <= std::size_t(n2); ++s)
    first_vertex[s + 1] = first_vertex[s] + std::size_t(offset[s * stride + std::size_t(rows)]);
  if (first_vertex.back() > std::size_t(std::numeric_limits<int>::max()))
    throw InputError("mask", "size", "a surface of under 2^31 vertices expected");
  mesh.positions.resize(first_vertex.back());  // Eigen's vectors: not zeroed, each written once below
  std::vector<int> at(first_vertex.back());    // each vertex's i

  // Where the vertex on the edge from voxel (i, j, k) one step along `axis` lies: where the
  // smoothed mask crosses 1/2, with each end kept at least 0.1 on its own side (docs/volumes.md,
  // "Meshing a mask"), so a vertex stays within its edge and a one-voxel-thin part keeps about 0.35
  // of a voxel of its thickness.
  auto vertex = [&](int i, int j, int k, int axis) -> Vec3 {  // Vec3: not an expression of p
    Vec3 p(i, j, k);
    double t = 0.5;
    if (options.smoothing > 0) {
      const bool first_in = b.run(b.row(j, k), i) & 1;
      const auto [g0, g1] = smooth.ends(b, i, j, k, axis);
      const float gin = std::max(first_in ? g0 : g1, 0.6f), gout = std::min(first_in ? g1 : g0, 0.4f);
      const double from_in = (gin - 0.5) / (gin - gout);
      t = first_in ? from_in : 1 - from_in;
    }
    p[axis] += t;
    return origin + to_world * p;
  };
  tbb::parallel_for(-1, n2, [&](int k) {
    int* o = offset.data() + std::size_t(k + 1) * stride;
    const int base = int(first_vertex[std::size_t(k + 1)]);
    for (int row = 0; row <= rows; ++row) o[row] += base;  // now the mesh's vertex ids
    int v = o[0];
    for (int row = 0; row < rows; ++row)
      row_edges(k, row, [&](int i, int j, int axis) {
        mesh.positions[std::size_t(v)] = vertex(i, j, k, axis);
        at[std::size_t(v++)] = i;
      });
  });

  // The cubes between slices k and k + 1, row pair by row pair: counted, then written. `emit` is
  // called with each cube's case and, when writing, the vertex ids by edge.
  const CaseTable& table = case_table();
  auto layer = [&](int k, auto&& emit, bool ids) {
    // Vertex ids by i + 1: x edges (dy, dz), y edges (dz), z edges (dy).
    std::vector<int> scratch(ids ? std::size_t(8) * std::size_t(n0 + 2) : 0, -1);
    auto column = [&](int list) { return scratch.data() + std::size_t(list) * std::size_t(n0 + 2); };
    auto row_of = [&](int kk, int row) {  // {first, one past the last} vertex of a row of slice kk
      const int* o = offset.data() + std::size_t(kk + 1) * stride + std::size_t(row);
      return std::array<int, 2>{o[0], o[1]};
    };
    for (int j = -1; j < n1; ++j) {
      const std::array<int, 2> none{0, 0};
      const std::array<std::array<int, 2>, 8> runs{
          j >= 0 && k >= 0 ? row_of(k, j) : none,                  // x edges (j, k)
          j + 1 < n1 && k >= 0 ? row_of(k, j + 1) : none,          // x edges (j + 1, k)
          j >= 0 && k + 1 < n2 ? row_of(k + 1, j) : none,          // x edges (j, k + 1)
          j + 1 < n1 && k + 1 < n2 ? row_of(k + 1, j + 1) : none,  // x edges (j + 1, k + 1)
          k >= 0 ? row_of(k, n1 + 1 + j) : none,                   // y edges (j, k)
          k + 1 < n2 ? row_of(k + 1, n1 + 1 + j) : none,           // y edges (j, k + 1)
          j >= 0 ? row_of(k, 2 * n1 + 1 + j) : none,               // z edges (j)
          j + 1 < n1 ? row_of(k, 2 * n1 + 1 + j + 1) : none};      // z edges (j + 1)
      int lo = n0, hi = -2;
      for (int list = 0; list < 8; ++list) {
        const auto [first, last] = runs[std::size_t(list)];
        if (first == last) continue;
        lo = std::min(lo, list < 4 ? at[std::size_t(first)] : at[std::size_t(first)] - 1);
        hi = std::max(hi, at[std::size_t(last - 1)]);
        if (ids)
          for (int v = first; v < last; ++v) column(list)[at[std::size_t(v)] + 1] = v;
      }
      if (lo > hi) continue;
      lo = std::max(lo, -1), hi = std::min(hi, n0 - 1);
      const std::uint64_t* r00 = b.row(j, k);
      const std::uint64_t* r10 = b.row(j + 1, k);
      const std::uint64_t* r01 = b.row(j, k + 1);
      const std::uint64_t* r11 = b.row(j + 1, k + 1);
      // 63 cubes at a time: each row's 64 voxels from the first cube on, and the cubes whose eight
      // corners are not all alike (the others have no crossing), visited by their set bits.
      for (int base = lo; base <= hi; base += 63) {
        const std::uint64_t w00 = b.run(r00, base), w10 = b.run(r10, base), w01 = b.run(r01, base),
                            w11 = b.run(r11, base);
        const std::uint64_t any = w00 | w00 >> 1 | w10 | w10 >> 1 | w01 | w01 >> 1 | w11 | w11 >> 1;
        const std::uint64_t all = w00 & w00 >> 1 & w10 & w10 >> 1 & w01 & w01 >> 1 & w11 & w11 >> 1;
        std::uint64_t mixed = any & ~all & ((std::uint64_t(1) << std::min(63, hi - base + 1)) - 1);
        for (; mixed; mixed &= mixed - 1) {
          const int o = __builtin_ctzll(mixed), i = base + o;
          const auto signs =
              unsigned((w00 >> o & 3) | (w10 >> o & 3) << 2 | (w01 >> o & 3) << 4 | (w11 >> o & 3) << 6);
          emit(signs, [&](int e) {
            if (e < 4) return column(e)[i + 1];                                   // x edge (dy, dz)
            if (e < 8) return column(4 + ((e - 4) >> 1))[i + ((e - 4) & 1) + 1];  // y edge dx, dz
            return column(6 + ((e - 8) >> 1))[i + ((e - 8) & 1) + 1];             // z edge dx, dy
          });
        }
      }
      if (ids)
        for (int list = 0; list < 8; ++list)  // clear what this row pair set
          for (int v = runs[std::size_t(list)][0]; v < runs[std::size_t(list)][1]; ++v)
            column(list)[at[std::size_t(v)] + 1] = -1;
    }
  };
  std::vector<std::size_t> first_triangle(std::size_t(n2) + 2, 0);  // by layer k + 1
  tbb::parallel_for(-1, n2, [&](int k) {
    std::size_t n = 0;
    layer(
        k, [&](unsigned signs, const auto&) { n += std::size_t(table.count[signs]); }, false);
    first_triangle[std::size_t(k + 2)] = n;
  });
  for (std::size_t l = 1; l < first_triangle.size(); ++l) first_triangle[l] += first_triangle[l - 1];
  mesh.triangles.resize(first_triangle.back());
  tbb::parallel_for(-1, n2, [&](int k) {
    std::array<int, 3>* out = mesh.triangles.data() + first_triangle[std::size_t(k + 1)];
    layer(
        k,
        [&](unsigned signs, const auto& id) {
          for (int t = 0; t < table.count[signs]; ++t) {
            const auto& tri = table.triangles[signs][std::size_t(t)];
            *out++ = {id(tri[0]), id(tri[1]), id(tri[2])};
          }
        },
        true);
  });
  // A mirrored placement (a direction matrix of determinant -1) turns the winding inside out.
  if (to_world.determinant() < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  if (options.normals) compute_vertex_normals(mesh);
  return mesh;
}

// The zero voxels around the box: the smoothing's radius and the edge one voxel beyond the box.
int margin(const MaskMeshOptions& options) { return 2 * options.smoothing + 1; }

void check(double iso, const MaskMeshOptions& options) {
  if (!std::isfinite(iso)) throw InputError("mask", "iso", "a finite iso-value expected");
  if (options.smoothing < 0 || options.smoothing > kMaskMeshMaxSmoothing)
    throw InputError(
        "mask", "smoothing",
        fmt::format("0 to {} passes expected, got {}", kMaskMeshMaxSmoothing, options.smoothing));
}

}  // namespace

TriangleMesh mesh_mask(const Volume& values, double iso, const MaskMeshOptions& options) {
  check(iso, options);
  const Bits b = make_bits(values.values.data(), values.geometry.dims, margin(options), iso);
  return mesh_bits(b, values.geometry, options);
}

TriangleMesh mesh_mask(const std::uint8_t* values, const VolumeGeometry& geometry, double iso,
                       const MaskMeshOptions& options) {
  check(iso, options);
  // value >= iso for bytes: value >= the smallest byte at or above iso.
  const double lowest = std::ceil(std::max(iso, 0.0));
  if (lowest > 255) return {};
  const Bits b = make_bits(values, geometry.dims, margin(options), std::uint8_t(lowest));
  return mesh_bits(b, geometry, options);
}

}  // namespace serpentine
