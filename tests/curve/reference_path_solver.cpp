// SPDX-License-Identifier: GPL-3.0-or-later
// The first exact frontier-DP solver, kept verbatim (std::unordered_map, 128-bit keys edited in place)
// as the "previous exact solver" the optimized one in src/curve/path.cpp is tested against.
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
#include <cmath>
#include <cstdint>
#include <string>
#include <unordered_map>

#include "reference_path_solver.h"
#include "serpentine/core/error.h"
#include "serpentine/core/progress.h"
#include "serpentine/curve/path.h"

namespace serpentine::test {
namespace {

__extension__ typedef unsigned __int128 Key;
constexpr unsigned kTerminal = 15;
constexpr int kMaxWidth = 9;  // 3*9+2 = 29 slots of 4 bits, bit 127 is the "done" flag
constexpr int kDoneBit = 127;

unsigned get(Key k, int slot) { return unsigned(k >> (4 * slot)) & 15u; }
Key put(Key k, int slot, unsigned v) {
  k &= ~(Key(15) << (4 * slot));
  return k | (Key(v) << (4 * slot));
}
bool is_done(Key k) { return (k >> kDoneBit) & 1; }

struct KeyHash {
  std::size_t operator()(Key k) const {
    auto mix = [](std::uint64_t x) {  // splitmix64 finaliser
      x ^= x >> 30, x *= 0xbf58476d1ce4e5b9ULL, x ^= x >> 27, x *= 0x94d049bb133111ebULL;
      return x ^ (x >> 31);
    };
    return std::size_t(mix(std::uint64_t(k)) ^ (mix(std::uint64_t(k >> 64)) * 0x9e3779b97f4a7c15ULL));
  }
};

/// One frontier state after a node: its key, best cost, the state it came from, and the node's
/// outgoing edges (bit 0 E, 1 SE, 2 S, 3 SW).
struct Entry {
  Key key;
  double cost;
  std::uint32_t parent;
  std::uint8_t out;
};

// Outgoing candidates of a node, in bit order: direction index (grid.h) and row/col step.
constexpr std::array<int, 4> kOutDir{0, 1, 2, 3};  // E, SE, S, SW

class FrontierSolver {
 public:
  FrontierSolver(const Grid& g, int s, int t, const PathOptions& options, Progress* progress)
      : g_(g), s_(s), t_(t), options_(options), progress_(progress), W_(g.cols) {
    last_included_ = -1;
    for (int id = 0; id < g.size(); ++id)
      if (!g.excluded[std::size_t(id)]) last_included_ = id;
    precompute_turns();
  }

  /// Runs the DP; returns the path's node ids, or an empty vector when none exists.
  std::vector<int> solve(double& cost, std::size_t& states, std::size_t& peak) {
    layers_.assign(1, {Entry{0, 0.0, 0, 0}});
    for (int v = 0; v < g_.size(); ++v) {
      layers_.push_back(step(v));
      states += layers_.back().size();
      peak = std::max(peak, layers_.back().size());
      if (progress_) progress_->update(std::size_t(v + 1));
      if (layers_.back().empty()) return {};
    }
    for (const Entry& e : layers_.back())
      if (is_done(e.key)) {
        cost = e.cost;
        return recover(e);
      }
    return {};
  }

 private:
  int slot(int col, int k) const { return 3 * col + k; }
  int west() const { return 3 * W_; }
  int hold() const { return 3 * W_ + 1; }
  int degree(int id) const { return g_.excluded[std::size_t(id)] ? 0 : (id == s_ || id == t_) ? 1 : 2; }

  void precompute_turns() {
    turn_.assign(std::size_t(g_.size()), {});
    for (int id = 0; id < g_.size(); ++id) {
      const Cell c = g_.cell(id);
      for (int a = 0; a < 8; ++a)
        for (int b = 0; b < 8; ++b) {
          const Cell na{c.row + kDirections[a].row, c.col + kDirections[a].col};
          const Cell nb{c.row + kDirections[b].row, c.col + kDirections[b].col};
          if (a == b || !g_.inside(na) || !g_.inside(nb)) continue;
          turn_[std::size_t(id)][std::size_t(a * 8 + b)] =
              turn_angle(g_.position[std::size_t(g_.id(na))], g_.position[std::size_t(id)],
                         g_.position[std::size_t(g_.id(nb))]);
        }
    }
  }

  int pending_into(Key k, int col) const {
    return (get(k, slot(col, 0)) != 0) + (get(k, slot(col, 1)) != 0) + (get(k, slot(col, 2)) != 0);
  }

  /// Relabels the fragment labels 1..14 in order of first appearance.
  Key canonical(Key k) const {
    std::array<unsigned, 16> map{};
    unsigned next = 1;
    for (int i = 0; i <= hold(); ++i) {
      const unsigned v = get(k, i);
      if (v == 0 || v == kTerminal) continue;
      if (!map[v]) map[v] = next++;
      k = put(k, i, map[v]);
    }
    return k;
  }

  static Key replace_label(Key k, int slots, unsigned from, unsigned to) {
    for (int i = 0; i < slots; ++i)
      if (get(k, i) == from) k = put(k, i, to);
    return k;
  }

  unsigned fresh_label(Key k) const {
    unsigned m = 0;
    for (int i = 0; i <= hold(); ++i)
      if (get(k, i) != kTerminal) m = std::max(m, get(k, i));
    if (m + 1 >= kTerminal) throw InputError("", "grid", "too many path fragments for the exact solver");
    return m + 1;
  }

  std::vector<Entry> step(int v) {
    const Cell cv = g_.cell(v);
    const int r = cv.row, c = cv.col;
    const std::vector<Entry>& prev = layers_.back();
    std::vector<Entry> next;
    std::unordered_map<Key, std::uint32_t, KeyHash> index;
    index.reserve(prev.size() * 2);
    auto emit = [&](Key k, double cost, std::uint32_t parent, std::uint8_t out) {
      auto [it, fresh] = index.emplace(k, std::uint32_t(next.size()));
      if (fresh) {
        next.push_back({k, cost, parent, out});
        if (next.size() > options_.max_states_per_node)
          throw InputError("", "grid", "too large for the exact solver (state limit reached)");
      } else if (cost < next[it->second].cost) {
        next[it->second] = {k, cost, parent, out};
      }
    };

    const int deg = degree(v);
    for (std::uint32_t i = 0; i < prev.size(); ++i) {
      const Key key = prev[i].key;
      // Incoming edges of v: from NW, N, NE (its column's slots) and from W.
      const std::array<unsigned, 4> in{get(key, slot(c, 0)), get(key, slot(c, 1)), get(key, slot(c, 2)),
                                       get(key, west())};
      constexpr std::array<int, 4> in_dir{5, 6, 7, 4};
      const unsigned parked = get(key, hold());
      // Column c now waits for (r+1, c): clear it and move the parked SE edge of (r, c-1) into it.
      Key base = put(put(put(put(put(key, slot(c, 0), parked), slot(c, 1), 0), slot(c, 2), 0), west(), 0),
                     hold(), 0);
      int d_in = 0;
      for (unsigned l : in) d_in += l != 0;
      if (d_in > deg || (is_done(key) && deg > 0)) continue;
      const int need = deg - d_in;
      for (unsigned mask = 0; mask < 16; ++mask) {
        if (__builtin_popcount(mask) != need) continue;
        if (!outgoing_allowed(mask, r, c, base, parked)) continue;
        Key k = base;
        double cost = prev[i].cost;
        // Gather the two edge directions for the turn and the labels for connectivity.
        std::array<int, 2> dirs{};
        std::array<unsigned, 2> labels{};
        int n = 0;
        for (int j = 0; j < 4; ++j)
          if (in[std::size_t(j)])
            dirs[std::size_t(n)] = in_dir[std::size_t(j)], labels[std::size_t(n++)] = in[std::size_t(j)];
        const int n_in = n;
        for (int j = 0; j < 4; ++j)
          if (mask & (1u << j)) dirs[std::size_t(n++)] = kOutDir[std::size_t(j)];
        if (deg == 2) cost += turn_[std::size_t(v)][std::size_t(dirs[0] * 8 + dirs[1])];
        // Connectivity.
        unsigned out_label = 0;
        bool completes = false;
        if (n_in == 2) {
          const unsigned a = labels[0], b = labels[1];
          if (a == kTerminal && b == kTerminal)
            completes = true;
          else if (a == kTerminal || b == kTerminal)
            k = replace_label(k, hold() + 1, a == kTerminal ? b : a, kTerminal);
          else if (a == b)
            continue;  // would close a cycle
          else
            k = replace_label(k, hold() + 1, b, a);
        } else if (n_in == 1 && need == 1) {
          out_label = labels[0];
        } else if (n_in == 1 && need == 0) {  // v is s or t, entered by its only edge
          if (labels[0] == kTerminal)
            completes = true;
          else
            k = replace_label(k, hold() + 1, labels[0], kTerminal);
        } else if (n_in == 0 && need == 2) {
          out_label = fresh_label(k);
        } else if (n_in == 0 && need == 1) {
          out_label = kTerminal;
        }
        if (completes) {
          if (v != last_included_ || k != 0) continue;  // s and t met before every node was visited
          k |= Key(1) << kDoneBit;
        }
        if (mask & 1u) k = put(k, west(), out_label);
        if (mask & 2u) k = put(k, hold(), out_label);
        if (mask & 4u) k = put(k, slot(c, 1), out_label);
        if (mask & 8u) k = put(k, slot(c - 1, 2), out_label);
        emit(canonical(k), cost, i, std::uint8_t(mask));
      }
    }
    return next;
  }

  /// Whether v = (r, c) may use the outgoing edges in `mask` (bit 0 E, 1 SE, 2 S, 3 SW).
  bool outgoing_allowed(unsigned mask, int r, int c, Key base, unsigned parked) const {
    const bool last_row = r + 1 >= g_.rows;
    auto target_ok = [&](int tr, int tc, int pending) {
      if (tr >= g_.rows || tc < 0 || tc >= W_) return false;
      const int id = tr * W_ + tc;
      return degree(id) > pending;
    };
    if ((mask & 1u) && !target_ok(r, c + 1, pending_into(base, c + 1))) return false;
    if ((mask & 2u) && (last_row || !target_ok(r + 1, c + 1, 0))) return false;
    if ((mask & 4u) && (last_row || !target_ok(r + 1, c, pending_into(base, c)))) return false;
    if (mask & 8u) {
      if (last_row || c == 0 || parked != 0) return false;  // parked SE of (r, c-1) would cross it
      if (!target_ok(r + 1, c - 1, pending_into(base, c - 1))) return false;
    }
    return true;
  }

  std::vector<int> recover(const Entry& final_entry) const {
    std::vector<std::array<int, 2>> adj(std::size_t(g_.size()), {-1, -1});
    auto link = [&](int a, int b) {
      for (int x : {a, b}) {
        auto& slots = adj[std::size_t(x)];
        (slots[0] < 0 ? slots[0] : slots[1]) = (x == a ? b : a);
      }
    };
    const Entry* e = &final_entry;
    for (int v = g_.size() - 1; v >= 0; --v) {
      const Cell cv = g_.cell(v);
      for (int j = 0; j < 4; ++j)
        if (e->out & (1u << j)) {
          const Cell d = kDirections[std::size_t(kOutDir[std::size_t(j)])];
          link(v, g_.id({cv.row + d.row, cv.col + d.col}));
        }
      e = &layers_[std::size_t(v)][e->parent];
    }
    std::vector<int> path{s_};
    int prev = -1, cur = s_;
    while (cur != t_) {
      const auto& a = adj[std::size_t(cur)];
      const int nxt = a[0] != prev ? a[0] : a[1];
      prev = cur, cur = nxt;
      path.push_back(cur);
    }
    return path;
  }

  const Grid& g_;
  int s_, t_;
  PathOptions options_;
  Progress* progress_;
  int W_;
  int last_included_;
  std::vector<std::array<double, 64>> turn_;
  std::vector<std::vector<Entry>> layers_;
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

std::string describe(Cell c) { return std::to_string(c.row) + "," + std::to_string(c.col); }

void check_request(const Grid& grid, Cell s, Cell t) {
  if (!grid.inside(s)) throw InfeasibleError("", "start", "node " + describe(s) + " is outside the grid");
  if (!grid.inside(t)) throw InfeasibleError("", "end", "node " + describe(t) + " is outside the grid");
  if (grid.is_excluded(s)) throw InfeasibleError("", "start", "node " + describe(s) + " is excluded");
  if (grid.is_excluded(t)) throw InfeasibleError("", "end", "node " + describe(t) + " is excluded");
  if (s == t && grid.included_count() > 1)
    throw InfeasibleError(
        "", "end",
        "start and end are the same node " + describe(s) + "; a Hamiltonian path needs two distinct ends");
  const int parts = count_components(grid);
  if (parts > 1)
    throw InfeasibleError("", "exclude",
                          "the excluded nodes cut the grid into " + std::to_string(parts) +
                              " pieces; no path can visit them all");
}

}  // namespace

PathResult reference_min_turn_path(const Grid& grid, Cell s, Cell t, const PathOptions& options,
                                   Progress* progress) {
  check_request(grid, s, t);
  PathResult result;
  if (s == t) {  // a single included node
    result.nodes = {s};
    return result;
  }
  const bool flip = grid.cols > grid.rows;
  const Grid g = flip ? transposed(grid) : grid;
  auto map_in = [&](Cell c) { return flip ? g.id({c.col, c.row}) : g.id(c); };
  if (g.cols > kMaxWidth)
    throw InputError("", "grid",
                     "the narrow side may be at most " + std::to_string(kMaxWidth) +
                         " nodes for the exact solver, got " + std::to_string(g.cols));
  FrontierSolver solver(g, map_in(s), map_in(t), options, progress);
  const std::vector<int> ids = solver.solve(result.total_turn_rad, result.states, result.peak_states);
  if (progress) progress->finish();
  if (ids.empty())
    throw InfeasibleError("", "grid",
                          "no Hamiltonian path from " + describe(s) + " to " + describe(t) +
                              " visits every node without crossing itself");
  for (int id : ids) {
    const Cell c = g.cell(id);
    result.nodes.push_back(flip ? Cell{c.col, c.row} : c);
  }
  return result;
}

}  // namespace serpentine::test
