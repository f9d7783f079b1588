// SPDX-License-Identifier: GPL-3.0-or-later
// Medial-axis thinning after Lee, Kashyap & Chu (1994).
//
// The Euler test is derived here rather than read from Lee's table: a voxel is a closed unit cube,
// and by inclusion–exclusion χ(X) = χ(X \ p) + χ(p) − χ(p ∩ (X \ p)), so deleting p keeps the Euler
// characteristic exactly when the part of p's boundary it shares with the remaining foreground (the
// faces, edges and corners of p that some foreground neighbour's cube contains) has χ = 1.
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdint>

#include "serpentine/skeleton/skeleton.h"

namespace serpentine {
namespace {

// The 3×3×3 neighbourhood as 27 bits, index (dx+1) + 3(dy+1) + 9(dz+1); the centre is bit 13.
using Cube = std::uint32_t;
constexpr int at(int dx, int dy, int dz) { return (dx + 1) + 3 * (dy + 1) + 9 * (dz + 1); }
constexpr Cube kCentre = Cube{1} << 13;

// The tests on bit masks, their tables made once: for each cell of the centre cube's boundary,
// the neighbours whose cubes contain it; for each neighbour, its 26-neighbours among the 26.
struct Tables {
  // A boundary cell is given by a sign per axis: 0 where the cell spans the cube (−½ to ½) and ±1
  // where it lies on that side (at ±½); its dimension is the number of zeros. A neighbour at
  // offset d contains the cell when, along each axis, d is 0 (spanning axes) or 0 or the sign.
  std::array<Cube, 26> covers{};
  std::array<int, 26> sign{};  // +1 for cells of even dimension, −1 for odd: their χ terms
  std::array<Cube, 27> adjacent{};
  Tables() {
    int c = 0;
    for (int sx = -1; sx <= 1; ++sx)
      for (int sy = -1; sy <= 1; ++sy)
        for (int sz = -1; sz <= 1; ++sz) {
          if (sx == 0 && sy == 0 && sz == 0) continue;  // the cube's interior is not on its boundary
          Cube m = 0;
          for (int dx : {0, sx})
            for (int dy : {0, sy})
              for (int dz : {0, sz})
                if (dx != 0 || dy != 0 || dz != 0) m |= Cube{1} << at(dx, dy, dz);
          covers[std::size_t(c)] = m;
          sign[std::size_t(c)] = ((sx == 0) + (sy == 0) + (sz == 0)) % 2 == 0 ? 1 : -1;
          ++c;
        }
    for (int a = 0; a < 27; ++a)
      for (int b = 0; b < 27; ++b) {
        const int ax = a % 3, ay = a / 3 % 3, az = a / 9, bx = b % 3, by = b / 3 % 3, bz = b / 9;
        if (a != b && a != 13 && b != 13 && std::abs(ax - bx) <= 1 && std::abs(ay - by) <= 1 &&
            std::abs(az - bz) <= 1)
          adjacent[std::size_t(a)] |= Cube{1} << b;
      }
  }
};
const Tables& tables() {
  static const Tables t;
  return t;
}

// χ of the subcomplex of the centre cube's boundary covered by foreground neighbours' cubes.
int shared_boundary_euler(Cube n) {
  const Tables& t = tables();
  int chi = 0;
  for (std::size_t c = 0; c < 26; ++c)
    if (n & t.covers[c]) chi += t.sign[c];
  return chi;
}

bool euler_invariant(Cube n) { return shared_boundary_euler(n) == 1; }

// One 26-connected component among the 26 neighbours (the centre excluded): grown from the
// lowest neighbour, a ring of neighbours at a time.
bool one_neighbour_component(Cube n) {
  n &= ~kCentre;
  if (n == 0) return false;
  const Tables& t = tables();
  Cube seen = n & (~n + 1), front = seen;
  while (front) {
    Cube grown = 0;
    for (Cube f = front; f; f &= f - 1) grown |= t.adjacent[std::size_t(__builtin_ctz(f))];
    front = grown & n & ~seen;
    seen |= front;
  }
  return seen == n;
}

int neighbour_count(Cube n) { return __builtin_popcount(n & ~kCentre); }

// Deletable: not an endpoint (one neighbour), Euler invariant, simple.
bool deletable(Cube n) { return neighbour_count(n) != 1 && euler_invariant(n) && one_neighbour_component(n); }

}  // namespace

void thin_voxels(std::vector<unsigned char>& voxels, const std::array<int, 3>& dims) {
  // Padded by one voxel of background, so every voxel has 26 neighbours.
  const int nx = dims[0] + 2, ny = dims[1] + 2, nz = dims[2] + 2;
  const std::ptrdiff_t sx = 1, sy = nx, sz = std::ptrdiff_t(nx) * ny;
  // The image, and its foreground voxels in order with their subfield (the parity of i, j, k),
  // found in the same pass (a parity image and a second pass over all voxels were most of the
  // setup, which was most of the time on a host slow to fault in fresh pages; docs/skeletons.md).
  std::vector<unsigned char> img(std::size_t(nx) * ny * nz, 0);
  struct Voxel {
    std::ptrdiff_t p;
    unsigned char subfield;
  };
  std::vector<Voxel> foreground;
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j) {
      const unsigned char* row =
          voxels.data() + std::size_t(j) * dims[0] + std::size_t(k) * dims[0] * dims[1];
      const std::ptrdiff_t start = 1 + std::ptrdiff_t(j + 1) * sy + std::ptrdiff_t(k + 1) * sz;
      for (int i = 0; i < dims[0]; ++i)
        if (row[i]) {
          img[std::size_t(start + i)] = 1;
          // Parity of the padded coordinates (i + 1, j + 1, k + 1), as the subfields were numbered.
          foreground.push_back({start + i, static_cast<unsigned char>(((i + 1) & 1) | ((j + 1) & 1) << 1 |
                                                                      ((k + 1) & 1) << 2)});
        }
    }
  std::ptrdiff_t offsets[27];
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) offsets[at(dx, dy, dz)] = dx * sx + dy * sy + dz * sz;
  auto cube = [&](std::ptrdiff_t p) {
    Cube n = 0;
    for (int m = 0; m < 27; ++m) n |= Cube(img[std::size_t(p + offsets[m])] != 0) << m;
    return n;
  };
  // The six border directions: the face neighbour that must be background.
  const std::ptrdiff_t borders[6] = {-sy, sy, sx, -sx, sz, -sz};
  std::array<std::vector<std::ptrdiff_t>, 8> borderline;  // by subfield
  for (bool changed = true; changed;) {
    changed = false;
    for (const std::ptrdiff_t border : borders) {
      // The border points of this direction, as the image is when the direction starts.
      for (auto& b : borderline) b.clear();
      for (const auto& [p, subfield] : foreground)
        if (img[std::size_t(p)] && !img[std::size_t(p + border)]) borderline[subfield].push_back(p);
      // Eight subfields by the parity of (i, j, k), one after the other, as Lee et al. do: no two
      // voxels of a subfield are neighbours, so deleting one cannot make its subfield's others
      // deletable. Deleting a whole border in one sweep instead lets each deletion expose the next,
      // and a bar two voxels thick is eaten from its end.
      // Each voxel is checked against the current image just before its deletion (the sequential
      // re-check: checking against the image as the direction started deletes whole thick bars and
      // cubes, scikit-image 3757, 6513). Within a subfield that is also the image the subfield
      // started with, since no deletion there touches another candidate's neighbourhood.
      // So a subfield's voxels are checked and deleted in parallel, with the same result as one
      // after another.
      for (const auto& field : borderline) {
        std::atomic<bool> deleted{false};
        tbb::parallel_for(tbb::blocked_range<std::size_t>(0, field.size(), 2048), [&](const auto& range) {
          bool any = false;
          for (std::size_t q = range.begin(); q != range.end(); ++q)
            if (const std::ptrdiff_t p = field[q]; deletable(cube(p))) img[std::size_t(p)] = 0, any = true;
          if (any) deleted = true;
        });
        changed = changed || deleted;
      }
    }
    foreground.erase(std::remove_if(foreground.begin(), foreground.end(),
                                    [&](const Voxel& v) { return !img[std::size_t(v.p)]; }),
                     foreground.end());
  }
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
        voxels[std::size_t(i) + std::size_t(j) * dims[0] + std::size_t(k) * dims[0] * dims[1]] =
            img[std::size_t(i + 1) + std::size_t(j + 1) * sy + std::size_t(k + 1) * sz];
}

SkeletonGraph thin_mask(const Volume& mask) {
  // Isotropic voxels of the smallest spacing, nearest voxel, in the mask's own frame.
  const VolumeGeometry& g = mask.geometry;
  const double h = g.spacing.minCoeff();
  std::array<int, 3> dims{};
  for (int a = 0; a < 3; ++a) dims[a] = std::max(1, int(std::lround((g.dims[a] - 1) * g.spacing[a] / h)) + 1);
  VolumeGeometry iso = g;
  iso.dims = dims;
  iso.spacing = Vec3(h, h, h);
  std::vector<unsigned char> voxels(std::size_t{1} * std::size_t(dims[0]) * std::size_t(dims[1]) *
                                    std::size_t(dims[2]));
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const Vec3 src = g.world_to_index(iso.index_to_world(Vec3(i, j, k)));
        const int a = int(std::lround(src.x())), b = int(std::lround(src.y())), c = int(std::lround(src.z()));
        const bool inside = a >= 0 && b >= 0 && c >= 0 && a < g.dims[0] && b < g.dims[1] && c < g.dims[2];
        voxels[std::size_t(i) + std::size_t(j) * dims[0] + std::size_t(k) * dims[0] * dims[1]] =
            inside && mask.at(a, b, c) != 0;
      }
  thin_voxels(voxels, dims);
  SkeletonGraph graph;
  std::vector<int> node(voxels.size(), -1);
  auto index = [&](int i, int j, int k) {
    return std::size_t(i) + std::size_t(j) * dims[0] + std::size_t(k) * dims[0] * dims[1];
  };
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
        if (voxels[index(i, j, k)]) {
          node[index(i, j, k)] = int(graph.nodes.size());
          graph.nodes.push_back(iso.index_to_world(Vec3(i, j, k)));
        }
  // 26-adjacency, each pair once (the 13 forward offsets).
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i) {
        const int a = node[index(i, j, k)];
        if (a < 0) continue;
        for (int dz = -1; dz <= 1; ++dz)
          for (int dy = -1; dy <= 1; ++dy)
            for (int dx = -1; dx <= 1; ++dx) {
              if (dz * 9 + dy * 3 + dx <= 0) continue;
              const int x = i + dx, y = j + dy, z = k + dz;
              if (x < 0 || y < 0 || z < 0 || x >= dims[0] || y >= dims[1] || z >= dims[2]) continue;
              if (const int b = node[index(x, y, z)]; b >= 0) graph.edges.emplace_back(a, b);
            }
      }
  return graph;
}

}  // namespace serpentine
