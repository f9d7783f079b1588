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
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <future>
#include <limits>
#include <memory>
#include <string>
#include <thread>

#include "serpentine/core/error.h"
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

void decode(const Key& k, int n, Slots& a) {
  for (int i = 0; i < n && i < 16; ++i) a[std::size_t(i)] = std::uint8_t((k.lo >> (4 * i)) & 15);
  for (int i = 16; i < n; ++i) a[std::size_t(i)] = std::uint8_t((k.hi >> (4 * (i - 16))) & 15);
}

std::uint64_t hash_key(const Key& k) {
  auto mix = [](std::uint64_t x) {  // splitmix64 finaliser
    x ^= x >> 30, x *= 0xbf58476d1ce4e5b9ULL, x ^= x >> 27, x *= 0x94d049bb133111ebULL;
    return x ^ (x >> 31);
  };
  return mix(k.lo ^ mix(k.hi + 0x9e3779b97f4a7c15ULL));
}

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
  void keep_best(std::size_t width) {
    if (keys.size() <= width) return;
    std::vector<std::uint32_t> order(keys.size());
    for (std::uint32_t i = 0; i < order.size(); ++i) order[i] = i;
    std::nth_element(order.begin(), order.begin() + std::ptrdiff_t(width), order.end(),
                     [&](std::uint32_t a, std::uint32_t b) {
                       if (costs[a] != costs[b]) return costs[a] < costs[b];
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
  /// The cost of state `k`, or infinity when the layer does not hold it.
  double find(const Key& k) const {
    const std::uint64_t hash = hash_key(k);
    const auto tag = std::uint32_t(hash >> 32);
    for (std::size_t h = std::size_t(hash) & mask_; table_[h].index; h = (h + 1) & mask_)
      if (table_[h].tag == tag && keys[table_[h].index - 1] == k) return costs[table_[h].index - 1];
    return std::numeric_limits<double>::infinity();
  }
  /// Drops what only path recovery needs.
  void drop_back_pointers() {
    parents = {};
    outs = {};
  }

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

enum class Mode { exact, beam, relaxed };

struct TimeLimitReached {};
struct Cancelled {};
struct StateLimitReached {};

/// What one run of the program found.
struct Outcome {
  std::vector<int> ids;  ///< the path (exact and beam), empty when none was found
  double cost = 0;
  bool found = false;
  std::size_t states = 0, peak = 0;
};

constexpr std::array<int, 4> kOutDir{0, 1, 2, 3};  // E, SE, S, SW (grid.h direction indices)

class FrontierDP {
 public:
  FrontierDP(const Grid& g, int s, int t, Mode mode, std::size_t beam_width, std::size_t max_states,
             std::chrono::steady_clock::time_point deadline, bool has_deadline, Progress* progress)
      : g_(g),
        s_(s),
        t_(t),
        mode_(mode),
        beam_width_(beam_width),
        max_states_(max_states),
        deadline_(deadline),
        has_deadline_(has_deadline),
        progress_(progress),
        W_(g.cols),
        n_(3 * g.cols + 2) {
    last_included_ = -1;
    for (int id = 0; id < g.size(); ++id)
      if (!g.excluded[std::size_t(id)]) last_included_ = id;
    precompute();
  }

  /// States costing more than `bound` (a known path's cost) are dropped: they cannot lead to a
  /// better path, since turning angles are never negative.
  void prune_above(double bound) { prune_above_ = bound + 1e-9; }

  /// Uses both cores for large layers.
  void use_two_threads() { parallel_ = true; }
  /// Stops the run (throwing Cancelled) soon after `*flag` turns true.
  void cancel_when(const std::atomic<bool>* flag) { cancel_ = flag; }
  /// Keeps every layer (for the cost-to-go table of a reversed relaxation).
  void keep_layers() { keep_layers_ = true; }
  std::vector<Layer>& kept_layers() { return kept_; }
  /// Prunes with `h`: a lower bound on the cost of completing a state after node v.
  void use_cost_to_go(const class CostToGo* h) { cost_to_go_ = h; }

  Outcome run() {
    Outcome out;
    // The live layer; with keep_layers() every layer stays in kept_ and `layer` refers to the last.
    Layer own;
    own.clear(1);
    own.offer(Key{}, 0.0, 0, 0);
    if (keep_layers_) kept_.reserve(std::size_t(g_.size()));
    const Layer* live = &own;
    for (int v = 0; v < g_.size(); ++v) {
      Layer next;
      next.clear(live->size());
      step(v, *live, next);
      if (mode_ == Mode::beam) next.keep_best(beam_width_);
      out.states += next.size();
      out.peak = std::max(out.peak, next.size());
      if (mode_ != Mode::relaxed) {
        back_parents_.push_back(std::move(next.parents));
        back_outs_.push_back(std::move(next.outs));
      }
      if (keep_layers_) {
        next.drop_back_pointers();
        kept_.push_back(std::move(next));
        live = &kept_.back();
      } else {
        own = std::move(next);
        live = &own;
      }
      if (progress_) progress_->update(std::size_t(v + 1));
      if (live->size() == 0) return out;
    }
    const Layer& layer = *live;
    for (std::uint32_t i = 0; i < layer.size(); ++i) {
      const bool accept = mode_ == Mode::relaxed ? (layer.keys[i] == Key{}) : layer.keys[i].done();
      if (!accept) continue;
      out.found = true;
      out.cost = layer.costs[i];
      if (mode_ != Mode::relaxed) out.ids = recover(i);
      break;
    }
    return out;
  }

 private:
  int slot(int col, int k) const { return 3 * col + k; }
  int west() const { return 3 * W_; }
  int hold() const { return 3 * W_ + 1; }
  int degree(int id) const { return g_.excluded[std::size_t(id)] ? 0 : (id == s_ || id == t_) ? 1 : 2; }

  void precompute() {
    turn_.assign(std::size_t(g_.size()), {});
    masks_.assign(std::size_t(g_.size()), {});
    for (int id = 0; id < g_.size(); ++id) {
      const Cell c = g_.cell(id);
      for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 8; ++b) {
          const Cell na{c.row + kDirections[std::size_t(a)].row, c.col + kDirections[std::size_t(a)].col};
          const Cell nb{c.row + kDirections[std::size_t(b)].row, c.col + kDirections[std::size_t(b)].col};
          if (a == b || !g_.inside(na) || !g_.inside(nb)) continue;
          turn_[std::size_t(id)][std::size_t(a * 8 + b)] =
              turn_angle(g_.position[std::size_t(g_.id(na))], g_.position[std::size_t(id)],
                         g_.position[std::size_t(g_.id(nb))]);
        }
      // Outgoing edge sets allowed by the grid alone (bounds, excluded targets), by edge count.
      for (unsigned mask = 0; mask < 16; ++mask) {
        bool ok = __builtin_popcount(mask) <= 2;
        for (int j = 0; j < 4 && ok; ++j) {
          if (!(mask & (1u << j))) continue;
          const Cell d = kDirections[std::size_t(kOutDir[std::size_t(j)])];
          const Cell to{c.row + d.row, c.col + d.col};
          ok = g_.inside(to) && !g_.is_excluded(to);
        }
        if (ok) masks_[std::size_t(id)][std::size_t(__builtin_popcount(mask))].push_back(std::uint8_t(mask));
      }
    }
  }

  int pending(const Slots& a, int col) const {
    return (a[std::size_t(slot(col, 0))] != 0) + (a[std::size_t(slot(col, 1))] != 0) +
           (a[std::size_t(slot(col, 2))] != 0);
  }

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
      if (mode_ == Mode::relaxed) {
        v = 1;
        continue;
      }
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
    std::exception_ptr error;
    std::thread helper([&] {
      try {
        step_range(v, prev, n / 2, n, other);
      } catch (...) {
        error = std::current_exception();
      }
    });
    try {
      step_range(v, prev, 0, n / 2, next);
    } catch (...) {
      helper.join();
      throw;
    }
    helper.join();
    if (error) std::rethrow_exception(error);
    for (std::uint32_t i = 0; i < other.size(); ++i)
      next.offer(other.keys[i], other.costs[i], other.parents[i], other.outs[i]);
    if (next.size() > max_states_) throw StateLimitReached{};
  }

  void step_range(int v, const Layer& prev, std::uint32_t begin, std::uint32_t end, Layer& next) const {
    const Cell cv = g_.cell(v);
    const int c = cv.col, deg = degree(v);
    constexpr std::array<int, 4> in_dir{5, 6, 7, 4};  // NW, N, NE, W as seen from v
    Slots a{}, base{}, b{};
    for (std::uint32_t i = begin; i < end; ++i) {
      if ((i & 4095) == 0 && cancel_ && cancel_->load(std::memory_order_relaxed)) throw Cancelled{};
      if (has_deadline_ && (i & 4095) == 0 && std::chrono::steady_clock::now() > deadline_)
        throw TimeLimitReached{};
      const Key& key = prev.keys[i];
      decode(key, n_, a);
      const std::array<std::uint8_t, 4> in{a[std::size_t(slot(c, 0))], a[std::size_t(slot(c, 1))],
                                           a[std::size_t(slot(c, 2))], a[std::size_t(west())]};
      const std::uint8_t parked = a[std::size_t(hold())];
      // Column c now waits for (r+1, c): clear it and move the parked SE edge of (r, c-1) into it.
      base = a;
      base[std::size_t(slot(c, 0))] = parked;
      base[std::size_t(slot(c, 1))] = base[std::size_t(slot(c, 2))] = base[std::size_t(west())] =
          base[std::size_t(hold())] = 0;
      int d_in = 0;
      for (std::uint8_t l : in) d_in += l != 0;
      if (d_in > deg || (key.done() && deg > 0)) continue;
      const int need = deg - d_in;
      for (std::uint8_t mask : masks_[std::size_t(v)][std::size_t(need)]) {
        // The frontier's own conditions: no crossing diagonals, no node entered more than its degree.
        if ((mask & 1u) && pending(base, c + 1) >= degree(v + 1)) continue;
        if ((mask & 4u) && pending(base, c) >= degree(v + W_)) continue;
        if ((mask & 8u) && (parked != 0 || pending(base, c - 1) >= degree(v + W_ - 1))) continue;
        b = base;
        double cost = prev.costs[i];
        std::array<int, 2> dirs{};
        std::array<std::uint8_t, 2> labels{};
        int n = 0;
        for (int j = 0; j < 4; ++j)
          if (in[std::size_t(j)])
            dirs[std::size_t(n)] = in_dir[std::size_t(j)], labels[std::size_t(n++)] = in[std::size_t(j)];
        const int n_in = n;
        for (int j = 0; j < 4; ++j)
          if (mask & (1u << j)) dirs[std::size_t(n++)] = kOutDir[std::size_t(j)];
        if (deg == 2) cost += turn_[std::size_t(v)][std::size_t(dirs[0] * 8 + dirs[1])];
        std::uint8_t out_label = 1;
        bool completes = false;
        if (mode_ != Mode::relaxed) {
          if (!connect(b, labels, n_in, need, out_label, completes)) continue;
          if (completes) {
            bool empty = true;
            for (int k = 0; k < n_ && empty; ++k) empty = b[std::size_t(k)] == 0;
            if (v != last_included_ || !empty) continue;  // s and t met before every node was visited
          }
        }
        if (mask & 1u) b[std::size_t(west())] = out_label;
        if (mask & 2u) b[std::size_t(hold())] = out_label;
        if (mask & 4u) b[std::size_t(slot(c, 1))] = out_label;
        if (mask & 8u) b[std::size_t(slot(c - 1, 2))] = out_label;
        if (cost > prune_above_) continue;  // already worse than a known path
        if (cost_to_go_) {  // no relaxed completion, or none cheap enough to beat the known path
          const double rest = remaining(v, b);
          if (std::isinf(rest) || cost + rest > prune_above_) continue;
        }
        canonicalize(b);
        next.offer(encode(b, n_, key.done() || completes), cost, i, mask);
      }
      if (next.size() > max_states_) throw StateLimitReached{};
    }
  }

  /// Joins fragments at the node (exact and beam): false when that would close a cycle.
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

  double remaining(int v, const Slots& b) const;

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
  std::chrono::steady_clock::time_point deadline_;
  bool has_deadline_;
  Progress* progress_;
  int W_, n_;
  int last_included_;
  std::vector<std::array<double, 64>> turn_;
  std::vector<std::array<std::vector<std::uint8_t>, 3>> masks_;  ///< per node, per edge count
  std::vector<std::vector<std::uint32_t>> back_parents_;
  std::vector<std::vector<std::uint8_t>> back_outs_;
  double prune_above_ = std::numeric_limits<double>::infinity();
  bool keep_layers_ = false;
  std::vector<Layer> kept_;
  const CostToGo* cost_to_go_ = nullptr;
  const std::atomic<bool>* cancel_ = nullptr;
  bool parallel_ = false;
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

/// A lower bound on the cost of completing any frontier state: the relaxation run on the grid
/// turned by 180 degrees, which processes the same nodes in reverse order. After forward node v
/// and reversed node n-2-v both programs have the same edges crossing the cut; the reversed one's
/// cost for that set of edges is the least turning any relaxed completion needs, and a set it
/// never reaches has no completion at all.
class CostToGo {
 public:
  CostToGo(const Grid& g, int s, int t, std::size_t max_states, const std::atomic<bool>* cancel = nullptr)
      : n_nodes_(g.size()), n_slots_(3 * g.cols + 2) {
    Grid r = g;
    for (int id = 0; id < g.size(); ++id) {
      r.position[std::size_t(n_nodes_ - 1 - id)] = g.position[std::size_t(id)];
      r.excluded[std::size_t(n_nodes_ - 1 - id)] = g.excluded[std::size_t(id)];
    }
    // The certificate: not bounded by the caller's time limit, only by the state limit.
    FrontierDP reversed(r, n_nodes_ - 1 - s, n_nodes_ - 1 - t, Mode::relaxed, 0, max_states,
                        std::chrono::steady_clock::time_point{}, false, nullptr);
    reversed.keep_layers();
    reversed.cancel_when(cancel);
    outcome_ = reversed.run();
    layers_ = std::move(reversed.kept_layers());
    // Forward slot -> reversed slot, cut by cut.
    map_.assign(std::size_t(n_nodes_), std::vector<int>(std::size_t(n_slots_), -1));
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
            map_[std::size_t(v)][std::size_t(a)] = b;
        }
      }
    }
  }
  /// Least cost of completing frontier `b` after node v (infinity: no completion exists).
  double operator()(int v, const Slots& b) const {
    if (v + 1 >= n_nodes_) {
      for (int i = 0; i < n_slots_; ++i)
        if (b[std::size_t(i)]) return std::numeric_limits<double>::infinity();
      return 0;
    }
    Slots r{};
    for (int i = 0; i < n_slots_; ++i) {
      if (!b[std::size_t(i)]) continue;
      const int j = map_[std::size_t(v)][std::size_t(i)];
      if (j < 0) return std::numeric_limits<double>::infinity();
      r[std::size_t(j)] = 1;
    }
    const std::size_t m = std::size_t(n_nodes_ - 2 - v);
    return m < layers_.size() ? layers_[m].find(encode(r, n_slots_, false))
                              : std::numeric_limits<double>::infinity();
  }

  /// The relaxation's own run: `found` false means no Hamiltonian path exists; `cost` bounds the
  /// optimum from below (the rotated grid has the same paths and turning angles).
  const Outcome& relaxation() const { return outcome_; }

 private:
  int n_nodes_, n_slots_;
  Outcome outcome_;
  std::vector<Layer> layers_;
  std::vector<std::vector<int>> map_;
};

double FrontierDP::remaining(int v, const Slots& b) const { return (*cost_to_go_)(v, b); }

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
  const auto start = std::chrono::steady_clock::now();
  const bool limited = options.time_limit_s > 0;
  const auto deadline = start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                    std::chrono::duration<double>(limited ? options.time_limit_s : 0));
  const std::size_t unlimited = std::numeric_limits<std::size_t>::max();
  // Bounds: the relaxation's optimum is below every Hamiltonian path (and if the relaxation has no
  // solution, no path exists); a path from a beam is above the optimum. When they meet, that path
  // is a proven optimum.
  double lower = 0;
  bool have_lower = false;
  Outcome best;
  // One beam of `width` states per node; its path, if better, becomes `into`, and its states are counted.
  auto run_beam = [&](std::size_t width, Outcome& into, std::size_t& states, std::size_t& peak) {
    FrontierDP beam(g, si, ti, Mode::beam, width, unlimited, deadline, false, nullptr);
    const Outcome o = beam.run();
    states += o.states;
    peak = std::max(peak, o.peak);
    if (o.found && (!into.found || o.cost < into.cost)) into = o;
  };
  auto try_beam = [&](std::size_t width) { run_beam(width, best, result.states, result.peak_states); };
  // The cost-to-go table of the rotated relaxation, or none when it is cancelled or too large (the
  // exact search then runs without it).
  auto build_cost_to_go = [&](const std::atomic<bool>* cancel) -> std::unique_ptr<CostToGo> {
    try {
      return std::make_unique<CostToGo>(g, si, ti, options.max_states_per_node, cancel);
    } catch (const StateLimitReached&) {
    } catch (const Cancelled&) {
    }
    return nullptr;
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
  // The bounds, on both cores: this thread runs the relaxation; the other runs the beams and then,
  // in case the bounds do not meet, the cost-to-go table the exact search prunes with. Each result
  // is deterministic and they are combined only when both are in, so the answer is too.
  std::unique_ptr<CostToGo> h;
  if (options.bounds_first) {
    std::atomic<bool> cancel{false};
    std::promise<void> beams_done;
    std::future<void> beams_ready = beams_done.get_future();
    Outcome beam_best;
    std::size_t beam_states = 0, beam_peak = 0;
    std::exception_ptr second_error;
    // Small grids finish before a thread would start: there the beams run first, on this thread.
    const bool two_threads = g.size() >= 36;
    auto second_work = [&](bool build_h) {
      try {
        for (std::size_t width = options.beam_width / 10; width <= options.beam_width; width *= 10)
          run_beam(width, beam_best, beam_states, beam_peak);
      } catch (...) {
        second_error = std::current_exception();
      }
      beams_done.set_value();
      if (second_error || !build_h) return;
      try {  // nothing may leave the thread
        h = build_cost_to_go(&cancel);
      } catch (...) {
        h.reset();
      }
    };
    std::thread second;
    if (two_threads)
      second = std::thread(second_work, true);
    else
      second_work(false);
    std::exception_ptr first_error;
    try {  // the certificate is not bounded by the caller's time limit, only by the state limit
      FrontierDP relaxed(g, si, ti, Mode::relaxed, 0, options.max_states_per_node,
                         std::chrono::steady_clock::time_point{}, false, nullptr);
      const Outcome o = relaxed.run();
      result.states += o.states;
      result.peak_states = o.peak;
      if (!o.found) throw no_path(s, t);
      lower = o.cost;
      have_lower = true;
    } catch (const StateLimitReached&) {
    } catch (...) {
      first_error = std::current_exception();
    }
    beams_ready.wait();
    best = beam_best;
    result.states += beam_states;
    result.peak_states = std::max(result.peak_states, beam_peak);
    if (first_error || second_error || met() || (limited && std::chrono::steady_clock::now() >= deadline))
      cancel = true;
    if (second.joinable()) second.join();
    if (first_error) std::rethrow_exception(first_error);
    if (second_error) std::rethrow_exception(second_error);
    if (met()) return answer(best, true, lower, "bounds");
    if (!h && !two_threads && have_lower && (!limited || std::chrono::steady_clock::now() < deadline))
      h = build_cost_to_go(nullptr);
    if (h) result.states += h->relaxation().states;
  }
  // The exact program, within the time and state limits.
  try {
    FrontierDP exact(g, si, ti, Mode::exact, 0, options.max_states_per_node, deadline, limited, progress);
    if (best.found) exact.prune_above(best.cost);
    if (h) exact.use_cost_to_go(h.get());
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
    try_beam(width);
  if (!best.found)
    throw InputError(
        "", "grid",
        "no path found within the limits (the exact search did not finish and the beam found none)");
  return answer(best, met(), have_lower ? lower : 0.0, "beam+relaxation");
}

}  // namespace serpentine
