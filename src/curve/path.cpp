// SPDX-License-Identifier: GPL-3.0-or-later
// The minimum-turn Hamiltonian path: a frontier dynamic program (see path.h), exact, with two
// variants of the same program for the anytime answer: a beam (the best K states per node: a
// feasible path, hence an upper bound) and a relaxation (fragment labels collapsed to "occupied":
// cycles allowed, hence a lower bound).
//
// Nodes are processed in row-major order on a grid at most 9 columns wide (the caller's grid is
// transposed when it is wider than tall). Before node (r, c) is processed, the frontier holds:
//   slot 3j+k, k in {0 NW, 1 N, 2 NE}: the edge entering the next unprocessed node of column j
//     (row r for j >= c, row r+1 for j < c) from its upper-left, upper or upper-right neighbour;
//   slot 3W:   the edge entering (r, c) from its left neighbour;
//   slot 3W+1: the down-right edge of (r, c-1), parked until column c moves on to row r+1.
// A slot holds 0 (no edge), a fragment label 1..14, or 15 for a fragment whose far end is s or t.
// Every fragment that does not end in s or t has exactly two frontier ends with the same label.
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <exception>
#include <limits>
#include <memory>
#include <string>
#include <thread>

#include "serpentine/core/error.h"
#include "serpentine/core/hash.h"
#include "serpentine/core/memory.h"
#include "serpentine/core/progress.h"
#include "serpentine/curve/path.h"

namespace serpentine {
namespace {

constexpr std::uint8_t kTerminal = 15;
constexpr int kMaxWidth = 9;  // 3*9+2 = 29 slots of 4 bits; the top bit of the key is "done"

/// A frontier state packed into 128 bits: slots 0..15 in `lo`, 16..28 in `hi`, done in hi's top bit.
struct Key {
  std::uint64_t lo = 0, hi = 0;
  bool operator==(const Key& o) const { return lo == o.lo && hi == o.hi; }
  bool done() const { return hi >> 63; }
};

using Slots = std::array<std::uint8_t, 32>;

Key encode(const Slots& a, int n, bool done) {
  Key k;
  for (int i = 0; i < n && i < 16; ++i) k.lo |= std::uint64_t(a[std::size_t(i)]) << (4 * i);
  for (int i = 16; i < n; ++i) k.hi |= std::uint64_t(a[std::size_t(i)]) << (4 * (i - 16));
  if (done) k.hi |= std::uint64_t(1) << 63;
  return k;
}

/// Unpacks `k` into `a` and returns its occupancy (a bit per slot that holds an edge).
std::uint32_t decode(const Key& k, int n, Slots& a) {
  std::uint32_t occ = 0;
  for (int i = 0; i < n; ++i) {
    const std::uint64_t word = i < 16 ? k.lo >> (4 * i) : k.hi >> (4 * (i - 16));
    a[std::size_t(i)] = std::uint8_t(word & 15);
    occ |= std::uint32_t((word & 15) != 0) << i;
  }
  return occ;
}

std::uint64_t hash_key(const Key& k) { return mix64(k.lo ^ mix64(k.hi + 0x9e3779b97f4a7c15ULL)); }

/// The live layer: keys and costs of the states after the current node, deduplicated by an
/// open-addressing table of 8-byte buckets (an index and 32 bits of the hash, so that a probe
/// that misses never touches the key array: the layers of wide grids do not fit in cache, and the
/// probes dominate the run time).
class Layer {
 public:
  void clear(std::size_t expected) {
    keys.clear(), costs.clear(), parents.clear(), outs.clear();
    std::size_t cap = 16;
    while (cap < 2 * expected) cap *= 2;
    table_.assign(cap, Bucket{});
    mask_ = cap - 1;
    keys.reserve(expected), costs.reserve(expected), parents.reserve(expected), outs.reserve(expected);
  }
  /// Keeps (key, cost) if it is new or cheaper than the state already there.
  void offer(const Key& k, double cost, std::uint32_t parent, std::uint8_t out) {
    if (2 * (keys.size() + 1) > table_.size()) grow();
    const std::uint64_t hash = hash_key(k);
    const auto tag = std::uint32_t(hash >> 32);
    std::size_t h = std::size_t(hash) & mask_;
    while (table_[h].index) {
      const Bucket& b = table_[h];
      if (b.tag == tag && keys[b.index - 1] == k) {
        const std::uint32_t i = b.index - 1;
        if (cost < costs[i]) costs[i] = cost, parents[i] = parent, outs[i] = out;
        return;
      }
      h = (h + 1) & mask_;
    }
    table_[h] = {std::uint32_t(keys.size() + 1), tag};
    keys.push_back(k), costs.push_back(cost), parents.push_back(parent), outs.push_back(out);
  }
  /// Keeps the `width` cheapest states (ties broken by key, so the result is deterministic).
  /// With `to_go`, states rank by their cost plus to_go's estimate of what completing them costs.
  void keep_best(std::size_t width, const std::vector<double>& to_go = {}) {
    if (keys.size() <= width) return;
    std::vector<std::uint32_t> order(keys.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    auto rank = [&](std::uint32_t i) { return to_go.empty() ? costs[i] : costs[i] + to_go[i]; };
    std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(width), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) {
                       if (rank(a) != rank(b)) return rank(a) < rank(b);
                       return keys[a].hi != keys[b].hi ? keys[a].hi < keys[b].hi : keys[a].lo < keys[b].lo;
                     });
    order.resize(width);
    std::sort(order.begin(), order.end());
    Layer kept;
    kept.clear(width);
    for (std::uint32_t i : order) kept.offer(keys[i], costs[i], parents[i], outs[i]);
    *this = std::move(kept);
  }
  std::size_t size() const { return keys.size(); }
  std::vector<Key> keys;
  std::vector<double> costs;
  std::vector<std::uint32_t> parents;
  std::vector<std::uint8_t> outs;  ///< the node's outgoing edges: bit 0 E, 1 SE, 2 S, 3 SW

 private:
  struct Bucket {
    std::uint32_t index = 0;  ///< 1 + position in the vectors; 0 = empty
    std::uint32_t tag = 0;    ///< the hash's upper half
  };
  void grow() {
    table_.assign(table_.size() * 2, Bucket{});
    mask_ = table_.size() - 1;
    for (std::uint32_t i = 0; i < keys.size(); ++i) {
      const std::uint64_t hash = hash_key(keys[i]);
      std::size_t h = std::size_t(hash) & mask_;
      while (table_[h].index) h = (h + 1) & mask_;
      table_[h] = {i + 1, std::uint32_t(hash >> 32)};
    }
  }
  std::vector<Bucket> table_;
  std::size_t mask_ = 0;
};

enum class Mode { exact, beam };

struct TimeLimitReached {};
struct StateLimitReached {};

/// What bounds a phase (docs/paths.md, "Limits"): a deadline, and a memory budget that the phase
/// turns into a state limit with its own bytes per state. Past either, the phase throws and the
/// solver falls back to the anytime answer.
struct Limits {
  std::chrono::steady_clock::time_point deadline{};
  bool timed = false;
  double memory_bytes = std::numeric_limits<double>::infinity();

  void check_time() const {
    if (timed && std::chrono::steady_clock::now() > deadline) throw TimeLimitReached{};
  }
  void check_memory(double bytes) const {
    if (bytes > memory_bytes) throw StateLimitReached{};
  }
};

// Bytes a state costs, measured from the tables' layouts: the relaxation keeps every layer (a
// sealed bucket of 8 bytes at a load of 1/2 to 1/4, so up to 32 bytes a state) and moves each live
// state through 16-byte lists; the exact search keeps 5 bytes a state for the way back and about
// 64 a live state (key, cost, parent, move and the hash table).
constexpr double kRelaxationKeptBytes = 32, kRelaxationLiveBytes = 64;
constexpr double kExactKeptBytes = 5, kExactLiveBytes = 64;

/// What one run of the program found.
struct Outcome {
  std::vector<int> ids;  ///< the path, empty when none was found
  double cost = 0;
  bool found = false;
  std::size_t states = 0, peak = 0;
};

constexpr std::array<int, 4> kOutDir{0, 1, 2, 3};  // E, SE, S, SW (grid.h direction indices)

/// What the frontier's occupancy alone decides, precomputed once per grid and shared by every run
/// on it. At node v = (r, c) only eleven slots matter: the three of columns c-1, c and c+1, the
/// west slot and the parked one (the node's "pattern"). For each pattern the table lists the
/// node's allowed sets of outgoing edges (bit 0 E, 1 SE, 2 S, 3 SW) with the turn they make:
/// degree 2 for inner nodes, 1 for s and t, 0 for excluded ones; no node entered more often than
/// its degree; never both diagonals of a square. An occupancy is a bit per frontier slot.
class Transitions {
 public:
  struct Move {
    std::uint8_t out;  ///< outgoing edges
    double turn;       ///< turning angle at v, radians (0 unless v has degree 2)
  };

  Transitions(const Grid& g, int s, int t) : g_(g), s_(s), t_(t), W_(g.cols) {
    const std::size_t nodes = std::size_t(g.size());
    offset_.assign(nodes * (kPatterns + 1), 0);
    clear_.resize(nodes);
    out_bits_.resize(nodes);
    for (int v = 0; v < g.size(); ++v) {
      const Cell cv = g.cell(v);
      const int c = cv.col, deg = degree(v);
      // Turning angles between any two of v's neighbours, by direction index.
      std::array<double, 64> turn{};
      for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 8; ++b) {
          const Cell na{cv.row + kDirections[std::size_t(a)].row, cv.col + kDirections[std::size_t(a)].col};
          const Cell nb{cv.row + kDirections[std::size_t(b)].row, cv.col + kDirections[std::size_t(b)].col};
          if (a != b && g.inside(na) && g.inside(nb))
            turn[std::size_t(a * 8 + b)] =
                turn_angle(g.position[std::size_t(g.id(na))], g.position[std::size_t(v)],
                           g.position[std::size_t(g.id(nb))]);
        }
      // Outgoing edge sets allowed by the grid alone (bounds, excluded targets).
      std::vector<std::uint8_t> masks;
      for (unsigned mask = 0; mask < 16; ++mask) {
        bool ok = __builtin_popcount(mask) <= 2;
        for (int j = 0; j < 4 && ok; ++j) {
          if (!(mask & (1u << j))) continue;
          const Cell d = kDirections[std::size_t(kOutDir[std::size_t(j)])];
          const Cell to{cv.row + d.row, cv.col + d.col};
          ok = g.inside(to) && !g.is_excluded(to);
        }
        if (ok) masks.push_back(std::uint8_t(mask));
      }
      constexpr std::array<int, 4> in_dir{5, 6, 7, 4};  // NW, N, NE, W as seen from v
      for (std::uint32_t p = 0; p < kPatterns; ++p) {
        offset_[std::size_t(v) * (kPatterns + 1) + p] = std::uint32_t(moves_.size());
        // Pattern bits: 0-2 column c-1, 3-5 column c (v's NW, N, NE edges), 6-8 column c+1, 9 west, 10
        // parked.
        const std::uint32_t in = ((p >> 3) & 7) | ((p >> 6) & 8);
        const bool parked = p & 1024u;
        if ((c == 0 && (p & 7u)) || (c + 1 == W_ && (p & 0x1C0u))) continue;  // no such column
        const int d_in = __builtin_popcount(in);
        if (d_in > deg) continue;
        for (std::uint8_t mask : masks) {
          if (__builtin_popcount(mask) != deg - d_in) continue;
          if ((mask & 1u) && __builtin_popcount((p >> 6) & 7) >= degree(v + 1)) continue;
          if ((mask & 4u) && int(parked) >= degree(v + W_)) continue;
          if ((mask & 8u) && (parked || __builtin_popcount(p & 7) >= degree(v + W_ - 1))) continue;
          std::array<int, 2> dirs{};
          int k = 0;
          for (int j = 0; j < 4; ++j)
            if (in & (1u << j)) dirs[std::size_t(k++)] = in_dir[std::size_t(j)];
          for (int j = 0; j < 4; ++j)
            if (mask & (1u << j)) dirs[std::size_t(k++)] = kOutDir[std::size_t(j)];
          moves_.push_back({mask, deg == 2 ? turn[std::size_t(dirs[0] * 8 + dirs[1])] : 0.0});
        }
      }
      offset_[std::size_t(v) * (kPatterns + 1) + kPatterns] = std::uint32_t(moves_.size());
      // After v: column c waits for (r+1, c), its NW slot taking the parked edge; west and parked clear.
      clear_[std::size_t(v)] = bits(c, 0) | bits(c, 1) | bits(c, 2) | bits(W_, 0) | bits(W_, 1);
      for (unsigned mask = 0; mask < 16; ++mask) {
        std::uint32_t o = 0;
        if (mask & 1u) o |= bits(W_, 0);              // E enters (r, c+1) from the west
        if (mask & 2u) o |= bits(W_, 1);              // SE is parked until column c+1 moves on
        if (mask & 4u) o |= bits(c, 1);               // S enters (r+1, c) from above
        if (mask & 8u && c > 0) o |= bits(c - 1, 2);  // SW enters (r+1, c-1) from its upper right
        out_bits_[std::size_t(v)][mask] = o;
      }
    }
  }

  int degree(int id) const {
    if (id < 0 || id >= g_.size() || g_.excluded[std::size_t(id)]) return 0;
    return (id == s_ || id == t_) ? 1 : 2;
  }

  /// The pattern of occupancy `occ` around node v.
  std::uint32_t pattern(int v, std::uint32_t occ) const {
    const int c = v % W_;
    std::uint32_t p = ((occ >> (3 * c)) & 7) << 3;
    if (c > 0) p |= (occ >> (3 * (c - 1))) & 7;
    if (c + 1 < W_) p |= ((occ >> (3 * (c + 1))) & 7) << 6;
    return p | ((occ >> (3 * W_)) & 3) << 9;
  }
  const Move* begin(int v, std::uint32_t p) const { return moves_.data() + offset_[index(v, p)]; }
  const Move* end(int v, std::uint32_t p) const { return moves_.data() + offset_[index(v, p) + 1]; }
  /// The frontier slots node v's outgoing edges `out` enter (a bit per slot).
  std::uint32_t out_slots(int v, std::uint8_t out) const { return out_bits_[std::size_t(v)][out]; }
  /// The occupancy after node v takes outgoing edges `out`.
  std::uint32_t apply(int v, std::uint32_t occ, std::uint8_t out) const {
    const std::uint32_t parked = (occ >> (3 * W_ + 1)) & 1;
    return (occ & ~clear_[std::size_t(v)]) | (parked << (3 * (v % W_))) | out_bits_[std::size_t(v)][out];
  }

 private:
  static constexpr std::uint32_t kPatterns = 2048;
  std::uint32_t bits(int col, int k) const { return 1u << (3 * col + k); }
  std::size_t index(int v, std::uint32_t p) const { return std::size_t(v) * (kPatterns + 1) + p; }
  const Grid& g_;
  int s_, t_, W_;
  std::vector<std::uint32_t> offset_;
  std::vector<Move> moves_;
  std::vector<std::uint32_t> clear_;
  std::vector<std::array<std::uint32_t, 16>> out_bits_;
};

/// Occupancies with their least cost, in an open-addressing table of (key, cost) buckets. A
/// relaxation layer is two of them, split by one bit of the hash so that two threads can fill a
/// layer at once.
class OccupancyTable {
 public:
  static std::uint32_t hash(std::uint32_t k) {  // murmur3's finaliser
    k ^= k >> 16, k *= 0x85ebca6bu, k ^= k >> 13, k *= 0xc2b2ae35u;
    return k ^ (k >> 16);
  }
  static int part(std::uint32_t k) { return int(hash(k) & 1); }

  /// Empties the table for about `expected` states, keeping its memory.
  void reset(std::size_t expected) {
    std::size_t cap = 16;
    while (cap < 2 * expected) cap *= 2;
    table_.assign(cap, Bucket{});
    size_ = 0;
  }
  void offer(std::uint32_t k, double cost) {
    if (2 * (size_ + 1) > table_.size()) grow();
    for (std::size_t h = slot(k, table_.size());; h = (h + 1) & (table_.size() - 1)) {
      Bucket& b = table_[h];
      if (b.key == kEmpty) {
        b = {k, cost};
        ++size_;
        return;
      }
      if (b.key == k) {
        b.cost = std::min(b.cost, cost);
        return;
      }
    }
  }
  /// Fetches the bucket where `k` starts its probe into the cache, ahead of offer(k).
  void prefetch(std::uint32_t k) const { __builtin_prefetch(&table_[slot(k, table_.size())], 1); }
  std::size_t size() const { return size_; }
  /// Calls f(key, cost) for every state, in table order.
  template <class F>
  void for_each(F&& f) const {
    for (const Bucket& b : table_)
      if (b.key != kEmpty) f(b.key, b.cost);
  }

  /// The table for lookups only: 8-byte buckets at the same places, each cost rounded down to a
  /// float (still a lower bound).
  class Sealed {
   public:
    Sealed() = default;
    explicit Sealed(const OccupancyTable& t) : buckets_(t.table_.size()) {
      for (std::size_t h = 0; h < buckets_.size(); ++h) {
        const Bucket& b = t.table_[h];
        float c = float(b.cost);
        if (double(c) > b.cost) c = std::nextafter(c, -std::numeric_limits<float>::infinity());
        buckets_[h] = {b.key, c};
      }
    }
    /// The cost of occupancy `k`, or infinity when the layer does not hold it.
    double find(std::uint32_t k) const {
      if (buckets_.empty()) return std::numeric_limits<double>::infinity();
      for (std::size_t h = slot(k, buckets_.size()); buckets_[h].key != kEmpty;
           h = (h + 1) & (buckets_.size() - 1))
        if (buckets_[h].key == k) return double(buckets_[h].cost);
      return std::numeric_limits<double>::infinity();
    }

   private:
    struct Entry {
      std::uint32_t key = kEmpty;
      float cost = 0;
    };
    std::vector<Entry> buckets_;
  };

 private:
  static constexpr std::uint32_t kEmpty = ~0u;  // occupancies use at most 29 bits
  struct Bucket {
    std::uint32_t key = kEmpty;
    double cost = 0;
  };
  static std::size_t slot(std::uint32_t k, std::size_t cap) { return std::size_t(hash(k) >> 1) & (cap - 1); }
  void grow() {
    std::vector<Bucket> old(table_.size() * 2);
    old.swap(table_);
    for (const Bucket& b : old) {
      if (b.key == kEmpty) continue;
      std::size_t h = slot(b.key, table_.size());
      while (table_[h].key != kEmpty) h = (h + 1) & (table_.size() - 1);
      table_[h] = b;
    }
  }
  std::vector<Bucket> table_;
  std::size_t size_ = 0;
};

/// The edges the frontier slots stand for just before `next` is processed (node ids of `g`;
/// {-1, -1} for slots that cannot hold an edge there).
std::vector<std::pair<int, int>> slot_edges(const Grid& g, int next) {
  const int W = g.cols, H = g.rows;
  std::vector<std::pair<int, int>> e(std::size_t(3 * W + 2), {-1, -1});
  if (next >= g.size()) return e;
  const Cell n = g.cell(next);
  constexpr std::array<Cell, 3> from{{{-1, -1}, {-1, 0}, {-1, 1}}};  // NW, N, NE of the target
  for (int j = 0; j < W; ++j)
    for (int k = 0; k < 3; ++k) {
      const Cell target{j >= n.col ? n.row : n.row + 1, j};
      const Cell source{target.row + from[std::size_t(k)].row, target.col + from[std::size_t(k)].col};
      if (g.inside(target) && g.inside(source)) e[std::size_t(3 * j + k)] = {g.id(source), g.id(target)};
    }
  if (n.col >= 1) e[std::size_t(3 * W)] = {g.id({n.row, n.col - 1}), next};
  if (n.col >= 1 && n.row + 1 < H)
    e[std::size_t(3 * W + 1)] = {g.id({n.row, n.col - 1}), g.id({n.row + 1, n.col})};
  return e;
}

/// Runs f(0) and f(1), on two threads when `parallel`; an exception in either is rethrown.
template <class F>
void both(bool parallel, F&& f) {
  if (!parallel) {
    f(0), f(1);
    return;
  }
  std::exception_ptr error;
  std::thread helper([&] {
    try {
      f(1);
    } catch (...) {
      error = std::current_exception();
    }
  });
  try {
    f(0);
  } catch (...) {
    helper.join();
    throw;
  }
  helper.join();
  if (error) std::rethrow_exception(error);
}

/// The relaxation: the same program with fragment labels forgotten, so that a state is only the
/// occupancy of the frontier. It admits a path from s to t plus disjoint cycles, a superset of the
/// Hamiltonian paths, so its optimum is a proven lower bound (and if it has no solution, no path
/// exists). It runs on the grid turned by 180 degrees, which has the same paths and turns and
/// processes the same nodes in reverse order, and keeps every layer: after forward node v and
/// reversed node n-2-v both programs see the same edges crossing the cut, so the reversed layer's
/// cost for a set of edges is the least turning any relaxed completion of a forward state with
/// those edges needs, and a set it never reached has no completion at all. That cost-to-go
/// prunes the exact search.
class Relaxation {
 public:
  Relaxation(const Grid& g, int s, int t, std::size_t max_states, const Limits& limits, Progress* progress)
      : n_nodes_(g.size()), n_slots_(3 * g.cols + 2) {
    Grid r = g;
    for (int id = 0; id < g.size(); ++id) {
      r.position[std::size_t(n_nodes_ - 1 - id)] = g.position[std::size_t(id)];
      r.excluded[std::size_t(n_nodes_ - 1 - id)] = g.excluded[std::size_t(id)];
    }
    const Transitions moves(r, n_nodes_ - 1 - s, n_nodes_ - 1 - t);
    layers_.resize(std::size_t(n_nodes_));
    int done = 0;  // nodes processed
    std::array<OccupancyTable, 2> live, next;
    std::array<std::array<std::vector<std::pair<std::uint32_t, double>>, 2>, 2> moved;  // [from][to part]
    live[0].reset(1), live[1].reset(1);
    live[std::size_t(OccupancyTable::part(0))].offer(0, 0.0);
    for (int v = 0; v < n_nodes_; ++v) {
      const std::size_t n = live[0].size() + live[1].size();
      if (n == 0) break;
      // Two phases, each on both threads: thread k takes the states of live part k and sorts their
      // moves by the part they land in; then thread k offers everything that lands in part k, in a
      // fixed order, and seals it. The tables are larger than the cache, so each bucket is
      // prefetched a few states before its offer.
      auto generate = [&](int k) {
        for (auto& out : moved[std::size_t(k)]) out.clear();
        live[std::size_t(k)].for_each([&](std::uint32_t occ, double cost) {
          const std::uint32_t p = moves.pattern(v, occ);
          for (const auto* m = moves.begin(v, p); m != moves.end(v, p); ++m) {
            const std::uint32_t after = moves.apply(v, occ, m->out);
            moved[std::size_t(k)][std::size_t(OccupancyTable::part(after))].push_back(
                {after, cost + m->turn});
          }
        });
      };
      auto insert = [&](int k) {
        OccupancyTable& into = next[std::size_t(k)];
        into.reset(n / 2);  // layers change size slowly
        for (const auto& from : moved) {
          const auto& list = from[std::size_t(k)];
          constexpr std::size_t kAhead = 8;
          for (std::size_t i = 0; i < list.size(); ++i) {
            if (i + kAhead < list.size()) into.prefetch(list[i + kAhead].first);
            into.offer(list[i].first, list[i].second);
          }
        }
        layers_[std::size_t(v)][std::size_t(k)] = OccupancyTable::Sealed(into);
      };
      both(n >= 4096, generate);
      both(n >= 4096, insert);
      const std::size_t size = next[0].size() + next[1].size();
      if (size > max_states) throw StateLimitReached{};
      states_ += size;
      peak_ = std::max(peak_, size);
      limits.check_memory(double(states_) * kRelaxationKeptBytes + double(size) * kRelaxationLiveBytes);
      limits.check_time();
      std::swap(live, next);
      done = v + 1;
      if (progress) progress->update(std::size_t(done));
    }
    if (done == n_nodes_ && live[0].size() + live[1].size() == 1)
      live[std::size_t(OccupancyTable::part(0))].for_each([&](std::uint32_t occ, double cost) {
        feasible_ = occ == 0;
        bound_ = cost;
      });
    // Forward slot -> reversed slot, cut by cut.
    map_.assign(std::size_t(n_nodes_), std::vector<std::int8_t>(std::size_t(n_slots_), -1));
    for (int v = 0; v + 1 < n_nodes_; ++v) {
      const auto fwd = slot_edges(g, v + 1);
      const auto rev = slot_edges(r, n_nodes_ - 1 - v);
      for (int a = 0; a < n_slots_; ++a) {
        if (fwd[std::size_t(a)].first < 0) continue;
        for (int b = 0; b < n_slots_; ++b) {
          const auto& e = rev[std::size_t(b)];
          if (e.first < 0) continue;
          const int x = n_nodes_ - 1 - e.first, y = n_nodes_ - 1 - e.second;
          if ((x == fwd[std::size_t(a)].first && y == fwd[std::size_t(a)].second) ||
              (y == fwd[std::size_t(a)].first && x == fwd[std::size_t(a)].second))
            map_[std::size_t(v)][std::size_t(a)] = std::int8_t(b);
        }
      }
    }
  }

  /// Whether any path-plus-cycles cover exists; when not, no Hamiltonian path does either.
  bool feasible() const { return feasible_; }
  /// The relaxation's optimum: a lower bound on every path's turning.
  double bound() const { return bound_; }
  std::size_t states() const { return states_; }
  std::size_t peak() const { return peak_; }

  /// Least cost of completing a forward state with occupancy `occ` after node v (infinity: no
  /// completion exists).
  double cost_to_go(int v, std::uint32_t occ) const {
    if (v + 1 >= n_nodes_) return occ ? std::numeric_limits<double>::infinity() : 0.0;
    std::uint32_t r = 0;
    const auto& map = map_[std::size_t(v)];
    for (std::uint32_t rest = occ; rest; rest &= rest - 1) {
      const int j = map[std::size_t(__builtin_ctz(rest))];
      if (j < 0) return std::numeric_limits<double>::infinity();
      r |= 1u << j;
    }
    const std::size_t m = std::size_t(n_nodes_ - 2 - v);
    return m < layers_.size() ? layers_[m][std::size_t(OccupancyTable::part(r))].find(r)
                              : std::numeric_limits<double>::infinity();
  }

 private:
  int n_nodes_, n_slots_;
  bool feasible_ = false;
  double bound_ = 0;
  std::size_t states_ = 0, peak_ = 0;
  std::vector<std::array<OccupancyTable::Sealed, 2>> layers_;  ///< after each reversed node, by part
  std::vector<std::vector<std::int8_t>> map_;
};

/// The exact program and the beam (see the top of the file).
class FrontierDP {
 public:
  FrontierDP(const Grid& g, const Transitions& moves, int s, int t, Mode mode, std::size_t beam_width,
             std::size_t max_states, const Limits& limits, Progress* progress)
      : g_(g),
        s_(s),
        t_(t),
        mode_(mode),
        beam_width_(beam_width),
        max_states_(max_states),
        limits_(limits),
        progress_(progress),
        moves_(moves),
        W_(g.cols),
        n_(3 * g.cols + 2) {
    last_included_ = -1;
    for (int id = 0; id < g.size(); ++id)
      if (!g.excluded[std::size_t(id)]) last_included_ = id;
  }

  /// States costing more than `bound` (a known path's cost) are dropped: they cannot lead to a
  /// better path, since turning angles are never negative.
  void prune_above(double bound) { prune_above_ = bound + 1e-9; }

  /// Uses both cores for large layers.
  void use_two_threads() { parallel_ = true; }
  /// Prunes with the relaxation's cost-to-go.
  void use_cost_to_go(const Relaxation* h) { cost_to_go_ = h; }

  Outcome run() {
    Outcome out;
    Layer live;
    live.clear(1);
    live.offer(Key{}, 0.0, 0, 0);
    for (int v = 0; v < g_.size(); ++v) {
      Layer next;
      next.clear(live.size());
      step(v, live, next);
      if (mode_ == Mode::beam && cost_to_go_ && next.size() > beam_width_) {
        std::vector<double> to_go(next.size());
        Slots a{};
        for (std::size_t i = 0; i < next.size(); ++i)
          to_go[i] = cost_to_go_->cost_to_go(v, decode(next.keys[i], n_, a));
        next.keep_best(beam_width_, to_go);
      } else if (mode_ == Mode::beam) {
        next.keep_best(beam_width_);
      }
      out.states += next.size();
      out.peak = std::max(out.peak, next.size());
      limits_.check_memory(double(out.states) * kExactKeptBytes + double(next.size()) * kExactLiveBytes);
      back_parents_.push_back(std::move(next.parents));
      back_outs_.push_back(std::move(next.outs));
      live = std::move(next);
      if (progress_) progress_->update(std::size_t(g_.size() + v + 1));  // after the relaxation's steps
      if (live.size() == 0) return out;
    }
    for (std::uint32_t i = 0; i < live.size(); ++i) {
      if (!live.keys[i].done()) continue;
      out.found = true;
      out.cost = live.costs[i];
      out.ids = recover(i);
      break;
    }
    return out;
  }

 private:
  int slot(int col, int k) const { return 3 * col + k; }
  int west() const { return 3 * W_; }
  int hold() const { return 3 * W_ + 1; }

  void replace(Slots& a, std::uint8_t from, std::uint8_t to) const {
    for (int i = 0; i < n_; ++i)
      if (a[std::size_t(i)] == from) a[std::size_t(i)] = to;
  }

  std::uint8_t fresh_label(const Slots& a) const {
    std::uint8_t m = 0;
    for (int i = 0; i < n_; ++i)
      if (a[std::size_t(i)] != kTerminal) m = std::max(m, a[std::size_t(i)]);
    if (m + 1 >= kTerminal) throw InputError("", "grid", "too many path fragments for the exact solver");
    return std::uint8_t(m + 1);
  }

  void canonicalize(Slots& a) const {
    std::array<std::uint8_t, 16> map{};
    std::uint8_t next = 1;
    for (int i = 0; i < n_; ++i) {
      std::uint8_t& v = a[std::size_t(i)];
      if (v == 0 || v == kTerminal) continue;
      if (!map[v]) map[v] = next++;
      v = map[v];
    }
  }

  /// One node: every state of `prev` extended by every allowed choice of the node's edges. Large
  /// layers are split over two threads, each filling its own table; the second half is merged
  /// into the first in order, so the layer is the same as a single thread's.
  void step(int v, const Layer& prev, Layer& next) {
    const std::uint32_t n = std::uint32_t(prev.size());
    if (!parallel_ || n < 16384) return step_range(v, prev, 0, n, next);
    Layer other;
    other.clear(prev.size() / 2);
    both(true,
         [&](int k) { k == 0 ? step_range(v, prev, 0, n / 2, next) : step_range(v, prev, n / 2, n, other); });
    for (std::uint32_t i = 0; i < other.size(); ++i)
      next.offer(other.keys[i], other.costs[i], other.parents[i], other.outs[i]);
    if (next.size() > max_states_) throw StateLimitReached{};
  }

  void step_range(int v, const Layer& prev, std::uint32_t begin, std::uint32_t end, Layer& next) const {
    const int c = v % W_;
    const bool deg0 = moves_.degree(v) == 0;
    Slots a{}, base{}, b{};
    for (std::uint32_t i = begin; i < end; ++i) {
      if ((i & 4095) == 0) limits_.check_time();
      const Key& key = prev.keys[i];
      if (key.done() && !deg0) continue;
      const std::uint32_t occ = decode(key, n_, a);
      const std::array<std::uint8_t, 4> in{a[std::size_t(slot(c, 0))], a[std::size_t(slot(c, 1))],
                                           a[std::size_t(slot(c, 2))], a[std::size_t(west())]};
      // Column c now waits for (r+1, c): clear it and move the parked SE edge of (r, c-1) into it.
      base = a;
      base[std::size_t(slot(c, 0))] = a[std::size_t(hold())];
      base[std::size_t(slot(c, 1))] = base[std::size_t(slot(c, 2))] = base[std::size_t(west())] =
          base[std::size_t(hold())] = 0;
      std::array<std::uint8_t, 2> labels{};
      int n_in = 0;
      for (std::uint8_t l : in)
        if (l) labels[std::size_t(n_in++)] = l;
      const std::uint32_t p = moves_.pattern(v, occ);
      for (const auto* m = moves_.begin(v, p); m != moves_.end(v, p); ++m) {
        const double cost = prev.costs[i] + m->turn;
        if (cost > prune_above_) continue;  // already worse than a known path
        const std::uint32_t after = moves_.apply(v, occ, m->out);
        if (cost_to_go_) {  // no relaxed completion, or none cheap enough to beat the known path
          const double rest = cost_to_go_->cost_to_go(v, after);
          if (std::isinf(rest) || cost + rest > prune_above_) continue;
        }
        b = base;
        std::uint8_t out_label = 1;
        bool completes = false;
        if (!connect(b, labels, n_in, __builtin_popcount(m->out), out_label, completes)) continue;
        if (completes && (v != last_included_ || after != 0))
          continue;  // s and t met before every node was visited
        for (std::uint32_t o = moves_.out_slots(v, m->out); o; o &= o - 1)
          b[std::size_t(__builtin_ctz(o))] = out_label;
        canonicalize(b);
        next.offer(encode(b, n_, key.done() || completes), cost, i, m->out);
      }
      if (next.size() > max_states_) throw StateLimitReached{};
    }
  }

  /// Joins fragments at the node: false when that would close a cycle.
  bool connect(Slots& b, const std::array<std::uint8_t, 2>& labels, int n_in, int need,
               std::uint8_t& out_label, bool& completes) const {
    if (n_in == 2) {
      const std::uint8_t x = labels[0], y = labels[1];
      if (x == kTerminal && y == kTerminal)
        completes = true;
      else if (x == kTerminal || y == kTerminal)
        replace(b, x == kTerminal ? y : x, kTerminal);
      else if (x == y)
        return false;
      else
        replace(b, y, x);
    } else if (n_in == 1 && need == 1) {
      out_label = labels[0];
    } else if (n_in == 1 && need == 0) {  // v is s or t, entered by its only edge
      if (labels[0] == kTerminal)
        completes = true;
      else
        replace(b, labels[0], kTerminal);
    } else if (n_in == 0 && need == 2) {
      out_label = fresh_label(b);
    } else if (n_in == 0 && need == 1) {
      out_label = kTerminal;
    }
    return true;
  }

  std::vector<int> recover(std::uint32_t final_index) const {
    std::vector<std::array<int, 2>> adj(std::size_t(g_.size()), {-1, -1});
    auto link = [&](int x, int y) {
      for (int p : {x, y}) {
        auto& slots = adj[std::size_t(p)];
        (slots[0] < 0 ? slots[0] : slots[1]) = (p == x ? y : x);
      }
    };
    std::uint32_t e = final_index;
    for (int v = g_.size() - 1; v >= 0; --v) {
      const Cell cv = g_.cell(v);
      const std::uint8_t out = back_outs_[std::size_t(v)][e];
      for (int j = 0; j < 4; ++j)
        if (out & (1u << j)) {
          const Cell d = kDirections[std::size_t(kOutDir[std::size_t(j)])];
          link(v, g_.id({cv.row + d.row, cv.col + d.col}));
        }
      e = back_parents_[std::size_t(v)][e];
    }
    std::vector<int> path{s_};
    int prev = -1, cur = s_;
    while (cur != t_) {
      const auto& nb = adj[std::size_t(cur)];
      const int nxt = nb[0] != prev ? nb[0] : nb[1];
      prev = cur, cur = nxt;
      path.push_back(cur);
    }
    return path;
  }

  const Grid& g_;
  int s_, t_;
  Mode mode_;
  std::size_t beam_width_, max_states_;
  Limits limits_;
  Progress* progress_;
  const Transitions& moves_;
  int W_, n_;
  int last_included_;
  std::vector<std::vector<std::uint32_t>> back_parents_;
  std::vector<std::vector<std::uint8_t>> back_outs_;
  double prune_above_ = std::numeric_limits<double>::infinity();
  const Relaxation* cost_to_go_ = nullptr;
  bool parallel_ = false;
};

Grid transposed(const Grid& g) {
  Grid t;
  t.rows = g.cols;
  t.cols = g.rows;
  t.box = {g.box.y0, g.box.x0, g.box.y1, g.box.x1};
  t.position.resize(g.position.size());
  t.excluded.resize(g.excluded.size());
  for (int r = 0; r < g.rows; ++r)
    for (int c = 0; c < g.cols; ++c) {
      const std::size_t from = std::size_t(g.id({r, c})), to = std::size_t(t.id({c, r}));
      t.position[to] = {g.position[from].y(), g.position[from].x()};
      t.excluded[to] = g.excluded[from];
    }
  return t;
}

void check_request(const Grid& grid, Cell s, Cell t) {
  if (!grid.inside(s)) throw InfeasibleError("", "start", "node " + cell_text(s) + " is outside the grid");
  if (!grid.inside(t)) throw InfeasibleError("", "end", "node " + cell_text(t) + " is outside the grid");
  if (grid.is_excluded(s)) throw InfeasibleError("", "start", "node " + cell_text(s) + " is excluded");
  if (grid.is_excluded(t)) throw InfeasibleError("", "end", "node " + cell_text(t) + " is excluded");
  if (s == t && grid.included_count() > 1)
    throw InfeasibleError(
        "", "end",
        "start and end are the same node " + cell_text(s) + "; a Hamiltonian path needs two distinct ends");
  const int parts = count_components(grid);
  if (parts > 1)
    throw InfeasibleError("", "exclude",
                          "the excluded nodes cut the grid into " + std::to_string(parts) +
                              " pieces; no path can visit them all");
}

InfeasibleError no_path(Cell s, Cell t) {
  return InfeasibleError("", "grid",
                         "no Hamiltonian path from " + cell_text(s) + " to " + cell_text(t) +
                             " visits every node without crossing itself");
}

}  // namespace

PathResult min_turn_path(const Grid& grid, Cell s, Cell t, const PathOptions& options, Progress* progress) {
  check_request(grid, s, t);
  PathResult result;
  if (s == t) {  // a single included node
    result.nodes = {s};
    return result;
  }
  const bool flip = grid.cols > grid.rows;
  const Grid g = flip ? transposed(grid) : grid;
  if (g.cols > kMaxWidth)
    throw InputError("", "grid",
                     "the narrow side may be at most " + std::to_string(kMaxWidth) + " nodes, got " +
                         std::to_string(g.cols));
  const int si = flip ? g.id({s.col, s.row}) : g.id(s), ti = flip ? g.id({t.col, t.row}) : g.id(t);
  auto to_cells = [&](const std::vector<int>& ids) {
    std::vector<Cell> cells;
    for (int id : ids) {
      const Cell c = g.cell(id);
      cells.push_back(flip ? Cell{c.col, c.row} : c);
    }
    return cells;
  };
  const Transitions moves(g, si, ti);  // shared by the beams and the exact search
  // The limits (docs/paths.md, "Limits"): the relaxation may take half the time, the exact search
  // the rest; the memory budget bounds both. The beams are bounded by their width.
  const auto start = std::chrono::steady_clock::now();
  const bool limited = options.time_limit_s > 0;
  auto after = [&](double seconds) {
    return start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                       std::chrono::duration<double>(seconds));
  };
  Limits exact_limits, relaxation_limits, beam_limits;
  exact_limits.timed = relaxation_limits.timed = limited;
  exact_limits.deadline = after(limited ? options.time_limit_s : 0);
  relaxation_limits.deadline = after(limited ? options.time_limit_s / 2 : 0);
  exact_limits.memory_bytes = relaxation_limits.memory_bytes = options.memory_budget_bytes > 0
                                                                   ? double(options.memory_budget_bytes)
                                                                   : 0.8 * double(memory_available());
  const std::size_t unlimited = std::numeric_limits<std::size_t>::max();
  // Bounds: the relaxation's optimum is below every Hamiltonian path (and if the relaxation has no
  // solution, no path exists); a path from a beam is above the optimum. When they meet, that path
  // is a proven optimum.
  double lower = 0;
  bool have_lower = false;
  Outcome best;
  // One beam of `width` states per node; its path, if cheaper, becomes `into`, and its states are counted.
  std::unique_ptr<Relaxation> relaxation;
  auto run_beam = [&](std::size_t width, Outcome& into, std::size_t& states, std::size_t& peak) {
    FrontierDP beam(g, moves, si, ti, Mode::beam, width, unlimited, beam_limits, nullptr);
    if (relaxation) beam.use_cost_to_go(relaxation.get());
    const Outcome o = beam.run();
    states += o.states;
    peak = std::max(peak, o.peak);
    if (o.found && (!into.found || o.cost < into.cost - 1e-9)) into = o;
  };
  auto met = [&] { return have_lower && best.found && best.cost - lower < 1e-9; };
  auto answer = [&](const Outcome& o, bool optimal, double bound, const char* method) {
    if (progress) progress->finish();
    result.nodes = to_cells(o.ids);
    result.total_turn_rad = o.cost;
    result.optimal = optimal;
    result.lower_bound_rad = optimal ? o.cost : std::min(bound, o.cost);
    result.method = method;
    return result;
  };
  // The bounds: the relaxation (on both cores), then the beam guided by its cost-to-go.
  if (options.bounds_first) {
    try {
      relaxation =
          std::make_unique<Relaxation>(g, si, ti, options.max_states_per_node, relaxation_limits, progress);
      result.states += relaxation->states();
      result.peak_states = relaxation->peak();
      if (!relaxation->feasible()) throw no_path(s, t);
      lower = relaxation->bound();
      have_lower = true;
    } catch (const StateLimitReached&) {
      relaxation.reset();  // no bound: the beam goes unguided and the exact search unpruned by it
    } catch (const TimeLimitReached&) {
      relaxation.reset();
    }
    run_beam(options.beam_width, best, result.states, result.peak_states);
    if (met()) return answer(best, true, lower, "bounds");
  }
  // The exact program, within the time and state limits, pruned by the best path and the
  // relaxation's cost-to-go.
  try {
    if (!options.exact_search) throw TimeLimitReached{};
    FrontierDP exact(g, moves, si, ti, Mode::exact, 0, options.max_states_per_node, exact_limits, progress);
    if (best.found) exact.prune_above(best.cost);
    if (relaxation) exact.use_cost_to_go(relaxation.get());
    exact.use_two_threads();
    const Outcome o = exact.run();
    result.states += o.states;
    result.peak_states = std::max(result.peak_states, o.peak);
    if (!o.found) throw no_path(s, t);
    return answer(o, true, o.cost, "exact");
  } catch (const TimeLimitReached&) {
  } catch (const StateLimitReached&) {
  }
  // Anytime: the best path found and the proven bound (0 when even the relaxation did not finish).
  for (std::size_t width = options.beam_width * 4; width <= options.beam_width * 64 && !best.found;
       width *= 4)
    run_beam(width, best, result.states, result.peak_states);
  if (!best.found)
    throw InputError(
        "", "grid",
        "no path found within the limits (the exact search did not finish and the beam found none)");
  return answer(best, met(), have_lower ? lower : 0.0, "beam+relaxation");
}

}  // namespace serpentine
