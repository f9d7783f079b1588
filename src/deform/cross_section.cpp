// SPDX-License-Identifier: GPL-3.0-or-later
// Image-swept volumes: a PNG cross-section's colours as layers, their 2D signed distances, swept.
#include "serpentine/deform/cross_section.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"

namespace serpentine {
namespace {

// Felzenszwalb and Huttenlocher's 1D squared distance transform of f (n values), in place: the
// lower envelope of the parabolas (q - v)² + f(v).
void edt_1d(std::vector<double>& f) {
  const std::size_t n = f.size();
  if (n == 0) return;
  std::vector<double> d(n), z(n + 1);
  std::vector<std::size_t> v(n);
  std::size_t k = 0;
  z[0] = -std::numeric_limits<double>::infinity();
  z[1] = std::numeric_limits<double>::infinity();
  auto meet = [&](std::size_t q, std::size_t r) {  // where the parabolas of q and r cross
    return ((f[q] + double(q) * double(q)) - (f[r] + double(r) * double(r))) /
           (2.0 * (double(q) - double(r)));
  };
  for (std::size_t q = 1; q < n; ++q) {
    double s = meet(q, v[k]);
    while (s <= z[k]) s = meet(q, v[--k]);  // z[0] = -inf ends it at k = 0
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = std::numeric_limits<double>::infinity();
  }
  k = 0;
  for (std::size_t q = 0; q < n; ++q) {
    while (z[k + 1] < double(q)) ++k;
    d[q] = (double(q) - double(v[k])) * (double(q) - double(v[k])) + f[v[k]];
  }
  f = d;
}

// The Euclidean distance from every pixel to the nearest pixel where `on` holds, in pixels.
std::vector<double> distance_to(const std::vector<bool>& on, int w, int h) {
  const double big = 1e12;  // "no pixel": large, yet small enough that q² still counts beside it
  std::vector<double> g(on.size());
  for (std::size_t i = 0; i < on.size(); ++i) g[i] = on[i] ? 0 : big;
  std::vector<double> line;
  for (int y = 0; y < h; ++y) {
    line.assign(g.begin() + std::ptrdiff_t(y) * w, g.begin() + std::ptrdiff_t(y + 1) * w);
    edt_1d(line);
    std::copy(line.begin(), line.end(), g.begin() + std::ptrdiff_t(y) * w);
  }
  line.resize(std::size_t(h));
  for (int x = 0; x < w; ++x) {
    for (int y = 0; y < h; ++y) line[std::size_t(y)] = g[std::size_t(y) * std::size_t(w) + std::size_t(x)];
    edt_1d(line);
    for (int y = 0; y < h; ++y)
      g[std::size_t(y) * std::size_t(w) + std::size_t(x)] = std::sqrt(line[std::size_t(y)]);
  }
  return g;
}

using Key = std::array<int, 3>;  // 5-bit colour

}  // namespace

double CrossSection::distance(std::size_t k, double x, double y) const {
  // Image-plane position to continuous pixel coordinates: the centre of the image is the curve.
  const double px = x / pixel_size + 0.5 * width - 0.5, py = -y / pixel_size + 0.5 * height - 0.5;
  const double cx = std::clamp(px, 0.0, double(width - 1)), cy = std::clamp(py, 0.0, double(height - 1));
  const int x0 = std::min(int(cx), width - 2 < 0 ? 0 : width - 2),
            y0 = std::min(int(cy), height - 2 < 0 ? 0 : height - 2);
  const int x1 = std::min(x0 + 1, width - 1), y1 = std::min(y0 + 1, height - 1);
  const double fx = cx - x0, fy = cy - y0;
  const auto& d = layers[k].distance;
  auto at = [&](int i, int j) { return double(d[std::size_t(j) * std::size_t(width) + std::size_t(i)]); };
  const double v =
      (1 - fy) * ((1 - fx) * at(x0, y0) + fx * at(x1, y0)) + fy * ((1 - fx) * at(x0, y1) + fx * at(x1, y1));
  // Past the image's border: the border's distance plus the way out to the point.
  const double ox = px - cx, oy = py - cy;  // zero inside the image
  return (v + std::sqrt(ox * ox + oy * oy)) * pixel_size;
}

CrossSection cross_section_from_image(const RgbaImage& image, double pixel_size, const std::string& source) {
  if (!(pixel_size > 0)) throw InputError(source, "pixel_size", "a pixel size > 0 expected");
  CrossSection out;
  out.width = image.width;
  out.height = image.height;
  out.pixel_size = pixel_size;
  const int w = image.width, h = image.height;
  auto key_of = [&](int x, int y) -> std::optional<Key> {
    const std::uint8_t* p = image.at(x, y);
    if (p[3] < 128) return std::nullopt;
    return Key{p[0] >> 3, p[1] >> 3, p[2] >> 3};
  };
  const std::optional<Key> empty = key_of(0, 0);
  std::map<Key, std::size_t> count;
  std::vector<std::optional<Key>> keys(std::size_t(w) * std::size_t(h));
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      auto k = key_of(x, y);
      if (k && empty && *k == *empty) k.reset();
      keys[std::size_t(y) * std::size_t(w) + std::size_t(x)] = k;
      if (k) ++count[*k];
    }
  // The layers' colours: most frequent first; a colour near one already taken, or on the line
  // between two (the empty colour among them: antialiased edges mix neighbours), joins them.
  std::vector<std::pair<std::size_t, Key>> by_count;
  for (const auto& [k, n] : count) by_count.emplace_back(n, k);
  std::stable_sort(by_count.begin(), by_count.end(),
                   [](const auto& a, const auto& b) { return a.first > b.first; });
  auto dist = [](const Key& a, const Key& b) {
    return std::sqrt(double((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                            (a[2] - b[2]) * (a[2] - b[2])));
  };
  auto to_segment = [](const Key& p, const Key& a, const Key& b) {
    const Vec3 pa(p[0] - a[0], p[1] - a[1], p[2] - a[2]), ba(b[0] - a[0], b[1] - a[1], b[2] - a[2]);
    const double t = ba.squaredNorm() > 0 ? std::clamp(pa.dot(ba) / ba.squaredNorm(), 0.0, 1.0) : 0.0;
    return (pa - t * ba).norm();
  };
  std::vector<Key> big;
  const Key none = empty.value_or(Key{-100, -100, -100});
  std::size_t coloured = 0;
  for (const auto& [k, n] : count) coloured += n;
  for (const auto& [n, k] : by_count) {
    if (double(n) < 0.0005 * double(coloured)) break;
    // A colour of 2% of the pixels is a layer even when it looks like a mix (grey between black and white).
    bool mixed = false;
    if (double(n) >= 0.02 * double(coloured)) {
      big.push_back(k);
      continue;
    }
    std::vector<Key> ends = big;
    if (empty) ends.push_back(none);
    for (std::size_t a = 0; a < ends.size() && !mixed; ++a) {
      mixed = dist(k, ends[a]) <= 2.0;
      for (std::size_t b = a + 1; b < ends.size() && !mixed; ++b)
        mixed = to_segment(k, ends[a], ends[b]) <= 1.0;
    }
    if (!mixed) big.push_back(k);
  }
  if (big.empty())
    throw InputError(source, "pixels", "a cross-section with at least one coloured region expected");
  // Each pixel's layer: its colour, or the nearest large colour.
  // Each pixel's layer (-1: empty). A pixel of a layer's colour with fewer than three neighbours
  // of that colour is an antialiased edge that happens to look like it (grey between black and
  // white), as is every pixel of another colour: those take the layer most of their decided
  // neighbours have, pass after pass, and the nearest colour when none is decided.
  constexpr int kUndecided = -2;
  std::vector<int> layer_of(keys.size(), -1);
  auto big_index = [&](const Key& k) {
    const auto it = std::find(big.begin(), big.end(), k);
    return it == big.end() ? kUndecided : int(it - big.begin());
  };
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (keys[i]) layer_of[i] = big_index(*keys[i]);
  auto neighbours = [&](std::size_t i, auto&& visit) {
    const int x = int(i % std::size_t(w)), y = int(i / std::size_t(w));
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if ((dx || dy) && x + dx >= 0 && y + dy >= 0 && x + dx < w && y + dy < h)
          visit(std::size_t(y + dy) * std::size_t(w) + std::size_t(x + dx));
  };
  std::vector<int> thin;
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (layer_of[i] >= 0) {
      int same = 0;
      neighbours(i, [&](std::size_t j) { same += keys[j] && *keys[j] == *keys[i]; });
      if (same < 3) thin.push_back(int(i));
    }
  for (int i : thin) layer_of[std::size_t(i)] = kUndecided;
  for (bool changed = true; changed;) {
    changed = false;
    std::vector<std::pair<std::size_t, int>> decided;
    for (std::size_t i = 0; i < keys.size(); ++i) {
      if (layer_of[i] != kUndecided) continue;
      std::map<int, int> votes;
      neighbours(i, [&](std::size_t j) {
        if (layer_of[j] != kUndecided) ++votes[layer_of[j]];
      });
      if (votes.empty()) continue;
      const auto best = std::max_element(votes.begin(), votes.end(),
                                         [](const auto& a, const auto& b) { return a.second < b.second; });
      decided.emplace_back(i, best->first);
    }
    for (const auto& [i, l] : decided) layer_of[i] = l, changed = true;
  }
  for (std::size_t i = 0; i < keys.size(); ++i)
    if (layer_of[i] == kUndecided) {
      double best_d = std::numeric_limits<double>::infinity();
      for (std::size_t b = 0; b < big.size(); ++b)
        if (const double d = dist(*keys[i], big[b]); d < best_d) best_d = d, layer_of[i] = int(b);
    }
  std::vector<CrossSectionLayer> layers(big.size());
  for (std::size_t b = 0; b < big.size(); ++b) {
    std::vector<bool> in(keys.size()), outside(keys.size());
    std::array<double, 3> rgb{0, 0, 0};
    for (std::size_t i = 0; i < keys.size(); ++i) {
      in[i] = layer_of[i] == int(b);
      outside[i] = !in[i];
      if (!in[i]) continue;
      ++layers[b].pixels;
      const int x = int(i % std::size_t(w)), y = int(i / std::size_t(w));
      const std::uint8_t* p = image.at(x, y);
      for (int c = 0; c < 3; ++c) rgb[std::size_t(c)] += p[c];
      const double r = std::hypot(x + 0.5 - 0.5 * w, y + 0.5 - 0.5 * h);
      layers[b].outer_radius = std::max(layers[b].outer_radius, r + 0.71);
      layers[b].mean_radius += r;
    }
    for (double& c : rgb) c /= double(layers[b].pixels) * 255.0;
    layers[b].color = srgb_to_linear(rgb[0], rgb[1], rgb[2]);
    layers[b].hex = fmt::format("#{:02x}{:02x}{:02x}", int(std::lround(rgb[0] * 255)),
                                int(std::lround(rgb[1] * 255)), int(std::lround(rgb[2] * 255)));
    layers[b].outer_radius *= pixel_size;
    layers[b].mean_radius *= pixel_size / double(layers[b].pixels);
    // Signed distance to the pixel squares' boundary, about half a pixel from the pixel centres.
    const std::vector<double> to_in = distance_to(in, w, h), to_out = distance_to(outside, w, h);
    layers[b].distance.resize(keys.size());
    for (std::size_t i = 0; i < keys.size(); ++i)
      layers[b].distance[i] = float(in[i] ? -(to_out[i] - 0.5) : to_in[i] - 0.5);
  }
  std::stable_sort(layers.begin(), layers.end(), [](const CrossSectionLayer& a, const CrossSectionLayer& b) {
    return a.mean_radius > b.mean_radius;
  });
  out.layers = std::move(layers);
  return out;
}

LevelSet sweep_cross_section(const CrossSection& section, std::size_t k, const SweepCurve& target,
                             const std::function<double(double)>& profile,
                             const std::function<double(double)>& roll_rad, double voxel_size,
                             const GridDeformOptions& options, GridDeformStats* stats) {
  auto make_field = [&]() -> LocalField {
    return [&](const Vec3& l) {
      const double scale = profile ? profile(l.x()) : 1.0, phi = roll_rad ? roll_rad(l.x()) : 0.0;
      const double c = std::cos(phi), s = std::sin(phi);
      const double x = (c * l.y() + s * l.z()) / scale, y = (-s * l.y() + c * l.z()) / scale;
      return section.distance(k, x, y) * scale;
    };
  };
  return sweep_level_set(target, make_field, voxel_size, options.half_width, options, stats);
}

}  // namespace serpentine
