// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/deform/sweep.h"

#include <fmt/format.h>
#include <tbb/parallel_for.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <unordered_map>

#include "serpentine/core/error.h"
#include "serpentine/core/hash.h"
#include "serpentine/curve/arc_length.h"
#include "serpentine/curve/clearance.h"
#include "serpentine/curve/nurbs.h"

namespace serpentine {
namespace {

using CellKey = std::array<int, 3>;

CellKey cell_of(const Vec3& p, double cell) {
  return {int(std::floor(p.x() / cell)), int(std::floor(p.y() / cell)), int(std::floor(p.z() / cell))};
}

std::uint64_t pack(const CellKey& c) {
  auto u = [](int v) { return std::uint64_t(std::uint32_t(v + (1 << 20)) & 0x1fffff); };
  return u(c[0]) | (u(c[1]) << 21) | (u(c[2]) << 42);
}

/// An empty slot of the cells' hash table (pack() uses 63 bits: kEmpty is never a cell).
constexpr std::uint64_t kEmpty = ~std::uint64_t(0);

}  // namespace

namespace {

std::vector<Frame> frames_every(const NurbsCurve& curve, double step, const Vec3& normal_hint) {
  if (!(step > 0)) throw std::invalid_argument("SweepCurve: a sample spacing > 0 expected");
  const ArcLength arc(curve);
  const int count = std::max(2, int(std::ceil(arc.total() / step)) + 1);
  return curve_frames(curve, arc, count, normal_hint);
}

}  // namespace

SweepCurve::SweepCurve(const NurbsCurve& curve, double step, const Vec3& normal_hint, double cell)
    : SweepCurve(frames_every(curve, step, normal_hint), cell) {}

SweepCurve::SweepCurve(std::vector<Frame> frames, double cell) : table_(std::move(frames)) {
  // Cells of a few steps: a query near the curve looks at a handful of samples.
  cell_ = cell > 0 ? std::max(cell, table_.step()) : 6 * table_.step();
  std::vector<CellKey> frame_cells;
  for (const Frame& f : table_.frames()) frame_cells.push_back(cell_of(f.origin, cell_));
  for (std::size_t i = 1; i < table_.frames().size(); ++i)
    chord_ = std::max(chord_, (table_.frames()[i].origin - table_.frames()[i - 1].origin).norm());
  bend_.assign(table_.frames().size(), {0.0, 0.0});
  for (std::size_t i = 1; i + 1 < table_.frames().size(); ++i) {
    const Vec3 &x = table_.frames()[i].origin, a = table_.frames()[i + 1].origin - x,
               b = table_.frames()[i - 1].origin - x;
    bend_[i] = {(a + b).norm(), 0.5 * (a.squaredNorm() + b.squaredNorm())};
  }
  std::vector<std::pair<std::uint64_t, int>> keyed;
  for (std::size_t i = 0; i < frame_cells.size(); ++i) keyed.emplace_back(pack(frame_cells[i]), int(i));
  std::sort(keyed.begin(), keyed.end());
  // Each occupied cell's bucket, found through a flat open-addressing table (half full at most):
  // a binary search of the sorted cells was a quarter of a vertex deformation's time.
  std::size_t size = 16;
  while (size < 2 * keyed.size()) size *= 2;
  hash_.assign(size, {kEmpty, -1});
  buckets_.clear();
  for (std::size_t n = 0; n < keyed.size(); ++n) {
    const auto [key, i] = keyed[n];
    if (n == 0 || keyed[n - 1].first != key) {
      std::size_t slot = mix64(key) & (size - 1);
      while (hash_[slot].first != kEmpty) slot = (slot + 1) & (size - 1);
      hash_[slot] = {key, int(buckets_.size())};
      buckets_.emplace_back();
    }
    buckets_.back().push_back(i);
  }
  lo_ = hi_ = frame_cells[0];
  for (const CellKey& c : frame_cells)
    for (int a = 0; a < 3; ++a) lo_[a] = std::min(lo_[a], c[a]), hi_[a] = std::max(hi_[a], c[a]);
  // Candidates per cell near the curve: the sample nearest a point p of a cell lies within d + h
  // of p, d the distance from the cell's centre q to its nearest sample and h the cell's half
  // diagonal, so within d + 2h of q. A query then scans one short list instead of rings of cells
  // (the ring search was 37% of a million-vertex deformation).
  constexpr int kRings = 2;
  constexpr std::size_t kMaxCells = std::size_t(1) << 22;
  std::size_t total = 1;
  for (int a = 0; a < 3; ++a) {
    near_lo_[a] = lo_[a] - kRings;
    near_dims_[a] = hi_[a] - lo_[a] + 1 + 2 * kRings;
    total = std::min(total * std::size_t(near_dims_[a]), kMaxCells + 1);  // no wrap-around
  }
  if (total > kMaxCells) {
    near_dims_ = {0, 0, 0};
    return;
  }
  std::vector<char> marked(total, 0);
  auto index = [&](const CellKey& c) { return std::size_t(near_cell(c)); };
  std::vector<CellKey> cells;
  for (const CellKey& c : frame_cells) {
    for (int dz = -kRings; dz <= kRings; ++dz)
      for (int dy = -kRings; dy <= kRings; ++dy)
        for (int dx = -kRings; dx <= kRings; ++dx) {
          const CellKey n{c[0] + dx, c[1] + dy, c[2] + dz};
          if (char& m = marked[index(n)]; !m) m = 1, cells.push_back(n);
        }
  }
  std::sort(cells.begin(), cells.end(),
            [&](const CellKey& a, const CellKey& b) { return index(a) < index(b); });
  std::vector<std::vector<int>> lists(cells.size());
  std::vector<char> convex(cells.size(), 0);
  const double half_diagonal = 0.5 * std::sqrt(3.0) * cell_;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells.size(), 64), [&](const auto& range) {
    for (std::size_t n = range.begin(); n != range.end(); ++n) {
      const Vec3 q = (Vec3(cells[n][0], cells[n][1], cells[n][2]) + Vec3::Constant(0.5)) * cell_;
      const double d = (table_.frames()[nearest_by_rings(q)].origin - q).norm();
      std::vector<int>& blocks = lists[n];
      for (int i : samples_near(q, d + 2 * half_diagonal))  // in curve order
        if (blocks.empty() || blocks.back() != i / kBlock) blocks.push_back(i / kBlock);
      // One run of consecutive blocks whose squared distances from every point of the cell are
      // convex along it (neighbourhood()'s certificate, the cell's half diagonal its spread).
      bool one = !blocks.empty() && blocks.back() - blocks.front() + 1 == int(blocks.size());
      const std::size_t first = one ? std::size_t(blocks.front()) * kBlock : 0;
      const std::size_t last =
          one ? std::min(table_.frames().size(), std::size_t(blocks.back() + 1) * kBlock) : 0;
      for (std::size_t i = first + 1; one && i + 1 < last; ++i)
        one =
            ((table_.frames()[i].origin - q).norm() + half_diagonal) * bend_[i].first < 0.5 * bend_[i].second;
      convex[n] = one;
    }
  });
  std::size_t listed = 0;
  for (const auto& list : lists) listed += list.size();
  if (listed > std::size_t(std::numeric_limits<int>::max())) {  // the ring search then serves every query
    near_dims_ = {0, 0, 0};
    return;
  }
  near_first_.assign(total + 1, 0);
  near_convex_.assign(total, 0);
  // Each sample's own cell takes its bucket (from the cells, not from the packed keys, which keep
  // 21 bits an axis).
  near_bucket_.assign(total, -1);
  for (std::size_t b = 0; b < buckets_.size(); ++b)
    for (int i : buckets_[b]) near_bucket_[index(frame_cells[std::size_t(i)])] = int(b);
  for (std::size_t n = 0; n < cells.size(); ++n) {
    near_first_[index(cells[n]) + 1] = int(lists[n].size());
    near_convex_[index(cells[n])] = convex[n];
  }
  for (std::size_t c = 0; c < total; ++c) near_first_[c + 1] += near_first_[c];
  near_samples_.reserve(std::size_t(near_first_.back()));
  for (auto& list : lists) near_samples_.insert(near_samples_.end(), list.begin(), list.end());
}

int SweepCurve::bucket(const CellKey& c) const {
  if (!near_bucket_.empty()) {  // the dense box holds every occupied cell
    const std::ptrdiff_t i = near_cell(c);
    return i < 0 ? -1 : near_bucket_[std::size_t(i)];
  }
  for (int a = 0; a < 3; ++a)
    if (c[std::size_t(a)] < lo_[std::size_t(a)] || c[std::size_t(a)] > hi_[std::size_t(a)]) return -1;
  const std::uint64_t k = pack(c);
  for (std::size_t i = mix64(k) & (hash_.size() - 1);; i = (i + 1) & (hash_.size() - 1)) {
    if (hash_[i].first == k) return hash_[i].second;
    if (hash_[i].first == kEmpty) return -1;
  }
}

std::ptrdiff_t SweepCurve::near_cell(const CellKey& c) const {
  for (int a = 0; a < 3; ++a)
    if (c[std::size_t(a)] < near_lo_[std::size_t(a)] ||
        c[std::size_t(a)] >= near_lo_[std::size_t(a)] + near_dims_[std::size_t(a)])
      return -1;
  return std::ptrdiff_t(c[0] - near_lo_[0]) +
         std::ptrdiff_t(near_dims_[0]) * (std::ptrdiff_t(c[1] - near_lo_[1]) +
                                          std::ptrdiff_t(near_dims_[1]) * std::ptrdiff_t(c[2] - near_lo_[2]));
}

std::size_t SweepCurve::nearest(const Vec3& p) const {
  const std::ptrdiff_t cell = near_cell(cell_of(p, cell_));
  if (cell < 0 || near_first_[std::size_t(cell)] == near_first_[std::size_t(cell) + 1])
    return nearest_by_rings(p);
  // The cell's blocks of kBlock consecutive samples: first the distance to each block's middle
  // sample, then the samples of the blocks that can hold one nearer than the nearest of those
  // middles (the samples of a block are at most kBlock / 2 chords from its middle). Scanning
  // every candidate sample instead was half of a vertex deformation's nearest-point search.
  const std::vector<Frame>& f = table_.frames();
  const int begin = near_first_[std::size_t(cell)], end = near_first_[std::size_t(cell) + 1];
  const std::size_t count = f.size();
  // Where the cell's samples are one convex run and the last query's nearest sample (on this
  // thread) lies in it, downhill from there: the queries of a surface come in order, and the next
  // one's nearest sample is a step or two away. The minimum of a convex sequence, the first of two
  // equal ones as below; a cache that changes no result, given up after a few steps.
  thread_local std::size_t hint = 0;
  if (near_convex_[std::size_t(cell)]) {
    const std::size_t first = std::size_t(near_samples_[std::size_t(begin)]) * kBlock;
    const std::size_t last =
        std::min(count, std::size_t(near_samples_[std::size_t(end - 1)] + 1) * kBlock) - 1;
    if (hint >= first && hint <= last) {
      constexpr int kMaxSteps = 12;
      std::size_t i = hint;
      auto d2 = [&](std::size_t j) { return (f[j].origin - p).squaredNorm(); };
      double d = d2(i);
      int steps = 0;
      if (double down; i > first && (down = d2(i - 1)) <= d) {
        do {
          --i, d = down, ++steps;
        } while (i > first && steps < kMaxSteps && (down = d2(i - 1)) <= d);
      } else {
        for (double up; i < last && steps < kMaxSteps && (up = d2(i + 1)) < d; ++i, d = up, ++steps) {
        }
      }
      if (steps < kMaxSteps) return hint = i;
    }
  }
  auto middle = [&](int block) { return std::min(count - 1, std::size_t(block) * kBlock + kBlock / 2); };
  constexpr int kMaxBlocks = 64;
  std::array<double, kMaxBlocks> to_middle;
  const int blocks = std::min(end - begin, kMaxBlocks);
  double bound = std::numeric_limits<double>::infinity();
  for (int b = 0; b < blocks; ++b) {
    to_middle[std::size_t(b)] = (f[middle(near_samples_[std::size_t(begin + b)])].origin - p).norm();
    bound = std::min(bound, to_middle[std::size_t(b)]);
  }
  bound += 0.5 * kBlock * chord_;
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (int n = begin; n < end; ++n) {  // in curve order: ties go to the first
    if (n - begin < blocks && to_middle[std::size_t(n - begin)] > bound) continue;
    const std::size_t first = std::size_t(near_samples_[std::size_t(n)]) * kBlock;
    for (std::size_t i = first; i < std::min(count, first + kBlock); ++i) {
      const double d = (f[i].origin - p).squaredNorm();
      if (d < best_d) best_d = d, best = i;
    }
  }
  return hint = best;
}

std::size_t SweepCurve::nearest_by_rings(const Vec3& p) const {
  const CellKey c = cell_of(p, cell_);
  std::size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  auto consider = [&](int b) {  // ties go to the first in curve order, as in nearest()
    for (int i : buckets_[std::size_t(b)]) {
      const double d = (table_.frames()[std::size_t(i)].origin - p).squaredNorm();
      if (d < best_d || (d == best_d && std::size_t(i) < best)) best_d = d, best = std::size_t(i);
    }
  };
  // Rings of cells at growing Chebyshev distance; a ring r + 1 holds nothing nearer than r cells.
  int reach = 0;
  for (int a = 0; a < 3; ++a) reach = std::max({reach, lo_[a] - c[a], c[a] - hi_[a]});
  constexpr int kMaxRing = 4;
  for (int r = 0; r <= kMaxRing; ++r) {
    if (best_d < std::pow(std::max(0, r - 1) * cell_, 2)) return best;
    if (r < reach) continue;
    for (int dz = -r; dz <= r; ++dz)
      for (int dy = -r; dy <= r; ++dy)
        for (int dx = -r; dx <= r; ++dx) {
          if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != r) continue;
          const int b = bucket({c[0] + dx, c[1] + dy, c[2] + dz});
          if (b >= 0) consider(b);
        }
  }
  if (best_d < std::pow(kMaxRing * cell_, 2)) return best;
  for (std::size_t i = 0; i < table_.frames().size(); ++i) {  // far from the curve: every sample
    const double d = (table_.frames()[i].origin - p).squaredNorm();
    if (d < best_d || (d == best_d && i < best)) best_d = d, best = i;
  }
  return best;
}

std::vector<int> SweepCurve::samples_near(const Vec3& centre, double radius) const {
  std::vector<int> out;
  const CellKey lo = cell_of(centre - Vec3::Constant(radius), cell_),
                hi = cell_of(centre + Vec3::Constant(radius), cell_);
  for (int z = std::max(lo[2], lo_[2]); z <= std::min(hi[2], hi_[2]); ++z)
    for (int y = std::max(lo[1], lo_[1]); y <= std::min(hi[1], hi_[1]); ++y)
      for (int x = std::max(lo[0], lo_[0]); x <= std::min(hi[0], hi_[0]); ++x) {
        const int b = bucket({x, y, z});
        if (b < 0) continue;
        for (int i : buckets_[std::size_t(b)])
          if ((table_.frames()[std::size_t(i)].origin - centre).squaredNorm() <= radius * radius)
            out.push_back(i);
      }
  std::sort(out.begin(), out.end());  // in curve order: neighbours in the list are neighbours on the curve
  return out;
}

std::optional<Vec3> SweepCurve::local(const Vec3& p, const std::vector<int>& candidates, double reach) const {
  // Coarse samples first: every k-th candidate and the first of every run of consecutive samples,
  // so each candidate is fewer than k steps along the curve after a coarse one. The nearest sample
  // is then searched in full only around coarse samples no farther than the coarse best plus k
  // steps (the triangle inequality along the curve). The coarse samples' squared distances are
  // kept for the second pass (each was a square root, computed twice, before).
  constexpr std::size_t k = 8;
  const std::size_t n = candidates.size();
  const std::vector<Frame>& f = table_.frames();
  thread_local std::vector<std::pair<std::size_t, double>> coarse;  // position, squared distance
  coarse.clear();
  double coarse_best = std::numeric_limits<double>::infinity();  // squared
  for (std::size_t q = 0; q < n; ++q)
    if (q % k == 0 || candidates[q] != candidates[q - 1] + 1) {
      const double d = (f[std::size_t(candidates[q])].origin - p).squaredNorm();
      coarse.emplace_back(q, d);
      coarse_best = std::min(coarse_best, d);
    }
  const double slack = double(k) * table_.step(), within = std::sqrt(coarse_best) + slack;
  if (within > reach + 2 * slack) return std::nullopt;
  double best_d = reach * reach;
  int best = -1;
  std::size_t searched = 0;  // positions below this were searched already
  for (const auto& [q, d] : coarse) {
    if (d > within * within) continue;
    for (std::size_t j = std::max(searched, q >= k ? q - k : 0); j < std::min(n, q + k + 1); ++j) {
      const double dj = (f[std::size_t(candidates[j])].origin - p).squaredNorm();
      if (dj <= best_d) best_d = dj, best = candidates[j];
    }
    searched = std::min(n, q + k + 1);
  }
  if (best < 0) return std::nullopt;
  return refine(p, std::size_t(best));
}

SweepCurve::Neighbourhood SweepCurve::neighbourhood(const Vec3& centre, double radius, double spread) const {
  Neighbourhood near;
  near.candidates = samples_near(centre, radius);
  const std::vector<int>& c = near.candidates;
  for (std::size_t q = 0; q < c.size(); ++q)
    if (q == 0 || c[q] != c[q - 1] + 1)
      near.runs.push_back({c[q], c[q]});
    else
      near.runs.back()[1] = c[q];
  // The squared distances from p to a run's samples x_i are a convex sequence where every
  // second difference |a|² + |b|² - 2 q·(a + b) is positive (a = x_i+1 - x_i, b = x_i-1 - x_i,
  // q = p - x_i): where |q|·|a + b| < (|a|² + |b|²) / 2, |q| at most the sample's distance from
  // the centre plus the spread. Asked with a factor of two to spare, for the rounding of the
  // distances the descent compares.
  near.convex = true;
  const std::vector<Frame>& f = table_.frames();
  for (const auto& [first, last] : near.runs) {
    for (int i = first + 1; near.convex && i < last; ++i) {
      const auto [bend, steps] = bend_[std::size_t(i)];
      near.convex = ((f[std::size_t(i)].origin - centre).norm() + spread) * bend < 0.5 * steps;
    }
    near.last.push_back((first + last) / 2);
  }
  return near;
}

std::optional<Vec3> SweepCurve::local(const Vec3& p, Neighbourhood& near, double reach) const {
  if (!near.convex) return local(p, near.candidates, reach);
  const std::vector<Frame>& f = table_.frames();
  auto d2 = [&](int i) { return (f[std::size_t(i)].origin - p).squaredNorm(); };
  double best_d = reach * reach;
  int best = -1;
  for (std::size_t r = 0; r < near.runs.size(); ++r) {
    const auto [first, last] = near.runs[r];
    // A convex sequence's minimum: downhill from the last query's, one way or the other; of two
    // equal ones the later, as the full search takes it.
    int i = near.last[r];
    double d = d2(i), down = i > first ? d2(i - 1) : d;
    if (down < d) {
      do {
        --i, d = down;
        down = i > first ? d2(i - 1) : d;
      } while (down < d);
    } else {
      while (i < last) {
        const double up = d2(i + 1);
        if (!(up <= d)) break;
        ++i, d = up;
      }
    }
    near.last[r] = i;
    if (d <= best_d) best_d = d, best = i;
  }
  if (best < 0) return std::nullopt;
  return refine(p, std::size_t(best));
}

Vec3 SweepCurve::local(const Vec3& p) const { return refine(p, nearest(p)); }

Vec3 SweepCurve::refine(const Vec3& p, std::size_t i) const {
  // The foot point: the arc length s where g(s) = (p - origin(s)) · tangent(s) is zero, origin and
  // tangent as at() has them (linear between samples, the tangents' blend normalized). Between two
  // samples g's sign is that of a quadratic in the blend weight, solved there; the segment is the
  // first from the nearest sample, towards g's sign, where g changes sign, at most four samples
  // away (past an end sample: the straight extension, where g falls by one per unit). Exact on
  // at()'s interpolation, with a dot product per sample visited (before: Newton's steps, each
  // three interpolations for a derivative by differences; docs/deformation.md, "Benchmarks").
  const std::vector<Frame>& f = table_.frames();
  const std::size_t last = f.size() - 1;
  constexpr int kReach = 4;
  const double inf = std::numeric_limits<double>::infinity();
  const double lo = i == 0 ? -inf : f[i].s - kReach * table_.step();
  const double hi = i == last ? inf : f[i].s + kReach * table_.step();
  auto g = [&](std::size_t j) { return (p - f[j].origin).dot(f[j].tangent); };
  auto solve = [&](std::size_t a, double ga, double gb) {  // g(s_a) = ga and g(s_a+1) = gb differ in sign
    const Frame &fa = f[a], &fb = f[a + 1];
    const Vec3 q = p - fa.origin, d = fb.origin - fa.origin, dt = fb.tangent - fa.tangent;
    // (q - w·d) · (ta + w·dt) = c + w·b + w²·a2: nearly linear (a2 is about step² × curvature),
    // with its one root in [0, 1] (g changes sign there). The roots are c / r and r / a2 for
    // r = -(b + sign(b)·√(b² - 4·a2·c)) / 2, neither a difference of near numbers; the one in
    // [0, 1] (the nearer, for rounding). One square root and two independent divisions instead of
    // the chord's root and three Newton steps, each waiting on a division.
    const double a2 = -d.dot(dt), b = q.dot(dt) - d.dot(fa.tangent), c = ga;
    const double r = -0.5 * (b + std::copysign(std::sqrt(std::max(0.0, b * b - 4 * a2 * c)), b));
    auto off = [&](double w) { return w >= 0 && w <= 1 ? 0.0 : w < 0 ? -w : w > 1 ? w - 1 : inf; };
    double w = 0, best = inf;
    for (const double x : {c / r, r / a2})
      if (off(x) < best) best = off(x), w = x;
    if (!(best < 1e-9)) w = ga / (ga - gb);  // neither (r or a2 zero): the chord's root
    return fa.s + std::clamp(w, 0.0, 1.0) * (fb.s - fa.s);
  };
  double s = f[i].s;
  const double gi = g(i);
  if (gi > 0) {
    double ga = gi;
    for (std::size_t a = i;; ++a) {
      if (a == last) {
        s = f[a].s + ga;
        break;
      }
      if (a == i + kReach) {
        s = hi;
        break;
      }
      if (const double gb = g(a + 1); gb <= 0) {
        s = solve(a, ga, gb);
        break;
      } else {
        ga = gb;
      }
    }
  } else if (gi < 0) {
    double gb = gi;
    for (std::size_t b = i;; --b) {
      if (b == 0) {
        s = f[b].s + gb;
        break;
      }
      if (b + kReach == i) {
        s = lo;
        break;
      }
      if (const double ga = g(b - 1); ga >= 0) {
        s = solve(b - 1, ga, gb);
        break;
      } else {
        gb = ga;
      }
    }
  }
  s = std::clamp(s, lo, hi);
  const Frame foot = at(s);
  const Vec3 d = p - foot.origin;
  return {s, d.dot(foot.normal), d.dot(foot.binormal)};
}

Vec3 SweepCurve::world(const Vec3& l) const {
  const Frame f = at(l.x());
  return f.origin + l.y() * f.normal + l.z() * f.binormal;
}

double SweepCurve::radius_of_curvature(double s) const {
  const double h = 2 * table_.step();
  const Frame a = at(std::max(0.0, s - h)), b = at(std::min(length(), s + h));
  const double angle = std::acos(std::clamp(a.tangent.dot(b.tangent), -1.0, 1.0));
  const double span = b.s - a.s;
  return angle > 1e-12 && span > 0 ? span / angle : std::numeric_limits<double>::infinity();
}

SweepMap::SweepMap(SweepCurve source, SweepCurve target, SweepOptions options)
    : source_(std::move(source)), target_(std::move(target)), options_(std::move(options)) {
  s0_ = options_.target_s0;
  s1_ = options_.target_s1 < 0 ? target_.length() : options_.target_s1;
  if (!(s1_ > s0_))
    throw std::invalid_argument("SweepMap: a stretch of the curve of positive length expected");
  stretch_ = (s1_ - s0_) / source_.length();
  cross_ = options_.scale * (options_.preserve_volume ? 1 / std::sqrt(stretch_) : 1.0);
}

Eigen::Matrix3d SweepMap::rotation_at(double s) const {
  const Frame a = source_.at(s);
  const double st = to_target(s);
  const Frame b = target_.at(st);
  const auto [c, sn] = roll_cos_sin(st);
  Eigen::Matrix3d from, to;
  from << a.tangent, a.normal, a.binormal;
  to << b.tangent, c * b.normal + sn * b.binormal, -sn * b.normal + c * b.binormal;
  return to * from.transpose();
}

Vec3 SweepMap::rigid(const Vec3& p, double s) const {
  const double st = to_target(s);
  return target_.at(st).origin + scale_at(st) * (rotation_at(s) * (p - source_.at(s).origin));
}

double SweepMap::roll_at(double st) const { return deg_to_rad(options_.roll_deg) * (st - s0_) / (s1_ - s0_); }

std::pair<double, double> SweepMap::roll_cos_sin(double st) const {
  if (options_.roll_deg == 0) return {1.0, 0.0};  // the usual case: no sine and cosine per point
  const double phi = roll_at(st);
  return {std::cos(phi), std::sin(phi)};
}

double SweepMap::scale_at(double st) const {
  return cross_ * (options_.profile ? options_.profile(st) : 1.0);
}

Vec3 SweepMap::forward(const Vec3& p) const {
  const Vec3 l = source_.local(p);
  const double st = to_target(l.x());
  const auto [c, s] = roll_cos_sin(st);
  const double k = scale_at(st);
  return target_.world({st, k * (c * l.y() - s * l.z()), k * (s * l.y() + c * l.z())});
}

Vec3 SweepMap::inverse(const Vec3& q, Vec3* target_local) const {
  const Vec3 l = target_.local(q);
  if (target_local) *target_local = l;
  return inverse_local(l);
}

Vec3 SweepMap::inverse_local(const Vec3& l) const {
  const double st = l.x();
  const auto [c, s] = roll_cos_sin(st);
  const double k = scale_at(st);
  return source_.world({(st - s0_) / stretch_, (c * l.y() + s * l.z()) / k, (-s * l.y() + c * l.z()) / k});
}

double RadialProfile::at(double s) const {
  if (radius.empty()) return 0;
  return radius[std::size_t(std::clamp(std::lround(s / bin), 0L, long(radius.size()) - 1))];
}

RadialProfile radial_profile(const SweepMap& map, const std::vector<Vec3>& points, double bin) {
  RadialProfile out;
  out.bin = bin;
  const std::size_t n = std::size_t(std::ceil(map.source().length() / bin)) + 1;
  std::vector<double> r(n, -1);
  out.s_min = std::numeric_limits<double>::infinity();
  out.s_max = -out.s_min;
  for (const Vec3& p : points) {
    const Vec3 l = map.source().local(p);
    const std::size_t b = std::size_t(std::clamp(std::lround(l.x() / bin), 0L, long(n) - 1));
    const double d = std::hypot(l.y(), l.z());
    r[b] = std::max(r[b], d);
    out.r_max = std::max(out.r_max, d);
    out.s_min = std::min(out.s_min, l.x());
    out.s_max = std::max(out.s_max, l.x());
  }
  if (points.empty()) out.s_min = out.s_max = 0;
  // Empty bins take the nearest filled one's radius; then each bin the max of itself and neighbours.
  for (std::size_t b = 0; b < n; ++b)
    if (r[b] < 0)
      for (std::size_t d = 1; d < n; ++d) {
        if (b >= d && r[b - d] >= 0) {
          r[b] = r[b - d];
          break;
        }
        if (b + d < n && r[b + d] >= 0) {
          r[b] = r[b + d];
          break;
        }
      }
  out.radius.assign(n, 0);
  for (std::size_t b = 0; b < n; ++b)
    out.radius[b] = std::max({r[b], b > 0 ? r[b - 1] : 0.0, b + 1 < n ? r[b + 1] : 0.0, 0.0});
  return out;
}

std::vector<FoldOver> find_fold_overs(const SweepMap& map, const std::function<double(double)>& radius) {
  // The structure's stretch of the target, sampled as the tubes are (1500 samples), each with the
  // radius mapped from the skeleton (with the focal caps' widening).
  const SweepCurve& target = map.target();
  const double s0 = map.to_target(0), s1 = map.to_target(map.source().length());
  constexpr int kSamples = 1500;
  std::vector<ClearanceSample> x;
  for (int i = 0; i < kSamples; ++i) {
    const double st = s0 + (s1 - s0) * i / (kSamples - 1);
    const double s = (st - s0) / std::max(map.stretch(), 1e-12);
    x.push_back({st, target.at(st).origin, radius(s) * map.scale_at(st), target.radius_of_curvature(st)});
  }
  std::vector<FoldOver> out;
  for (const ClearancePlace& p : measure_clearance(x).places) {
    FoldOver f;
    static_cast<ClearancePlace&>(f) = p;
    f.remedy = p.kind == FoldKind::curvature
                   ? fmt::format(
                         "the structure is {:.2f} times the bend's radius of curvature: scale it by {:.2f} "
                         "or less, raise curve.depth.change to open the bend, or compress the inside of "
                         "the bend",
                         f.ratio, 1 / f.ratio)
                   : fmt::format(
                         "the rows at arc lengths {:.1f} and {:.1f} touch: raise curve.depth.change or "
                         "enlarge curve.box so they part, or scale the structure by {:.2f} or less",
                         f.s, f.other_s, 1 / f.ratio);
    out.push_back(f);
  }
  return out;
}

}  // namespace serpentine
