// SPDX-License-Identifier: GPL-3.0-or-later
// OpenVDB level sets and their meshes (docs/volumes.md). Masks are in mask.cpp, .vdb files in
// vdb_io.cpp, the resolution pyramid in pyramid.cpp.
//
// A level set is built straight from the field iso - value (docs/volumes.md, "Level sets"): the
// volume's voxels next to the crossing, in its own placement (anisotropic spacing and direction
// cosines included), seed a band on an axis-aligned grid of cubic voxels; the band's voxels sample
// the field trilinearly and a fast sweep over the band (sweep_band) turns it into distance. Each voxel keeps
// the field's sign, so cavities stay.
#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Filter.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/Prune.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/parallel_for.h>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <limits>
#include <unordered_map>

#include "serpentine/core/error.h"
#include "serpentine/core/memory.h"
#include "serpentine/volume/level_set.h"
#include "serpentine/volume/openvdb_support.h"

namespace serpentine {

void ensure_openvdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

openvdb::math::Transform::Ptr openvdb_transform(const VolumeGeometry& g) {
  const Eigen::Matrix3d a = g.index_to_world_matrix();
  const openvdb::math::Mat4d m(a(0, 0), a(1, 0), a(2, 0), 0.0,  //
                               a(0, 1), a(1, 1), a(2, 1), 0.0,  //
                               a(0, 2), a(1, 2), a(2, 2), 0.0,  //
                               g.origin.x(), g.origin.y(), g.origin.z(), 1.0);
  return openvdb::math::Transform::createLinearTransform(m);
}

LevelSet::LevelSet() : impl_(std::make_unique<Impl>()) {}
LevelSet::~LevelSet() = default;
LevelSet::LevelSet(LevelSet&&) noexcept = default;
LevelSet& LevelSet::operator=(LevelSet&&) noexcept = default;
LevelSet::LevelSet(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

double LevelSet::voxel_size() const { return impl_->grid ? impl_->grid->voxelSize()[0] : 0.0; }
std::size_t LevelSet::active_voxels() const { return impl_->grid ? impl_->grid->activeVoxelCount() : 0; }
std::string LevelSet::name() const { return impl_->grid ? impl_->grid->getName() : std::string(); }
void LevelSet::set_name(const std::string& name) {
  if (impl_->grid) impl_->grid->setName(name);
}

double LevelSet::distance(const Vec3& world) const {
  const auto& grid = *impl_->grid;
  const auto accessor = grid.getConstAccessor();  // the sampler keeps a reference to it
  openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler> sampler(
      accessor, grid.transform());
  return sampler.wsSample(openvdb::Vec3d(world.x(), world.y(), world.z()));
}

namespace {

using Region = std::pair<std::array<int, 3>, std::array<int, 3>>;

// A narrow band's needs, checked before OpenVDB allocates it (docs/architecture.md, "Errors"): its
// voxels are about the crossing voxels times the band's thickness, and the conversion holds a
// float grid, a mask and the sweeping's own copy beside them (about 16 bytes a voxel with the
// trees). The grid's coordinates are 32-bit: the structure's extent must span fewer than 10^7
// voxels. A voxel size of 0.0001 mm ran OpenVDB out of memory (an abort in a worker thread) or into
// "Non-zero scale values required".
void require_band(double crossings, double extent, double h, int reach) {
  if (!(extent / h < 1e7))
    throw InputError(
        "volume", "voxel_size",
        fmt::format("a voxel size above {:.3g} expected for a structure {:.4g} across (OpenVDB's "
                    "grids span at most 10^7 voxels), got {:.3g}",
                    extent / 1e7, extent, h));
  const double voxels = crossings * (2.0 * reach + 1);
  require_memory(voxels * 16, fmt::format("the level set's narrow band at voxel size {:.3g}", h), "volume",
                 "voxel_size");
}

// A mesh's band: about its area over h², times the band's width (both sides).
void require_mesh_band(const std::vector<openvdb::Vec3s>& points,
                       const std::vector<openvdb::Vec3I>& triangles, double h, double half_width) {
  if (points.empty()) return;
  double area = 0;
  openvdb::Vec3s lo = points.front(), hi = lo;
  for (const auto& p : points)
    lo = openvdb::math::minComponent(lo, p), hi = openvdb::math::maxComponent(hi, p);
  for (const auto& t : triangles)
    area += 0.5 * double(((points[t[1]] - points[t[0]]).cross(points[t[2]] - points[t[0]])).length());
  const int reach = int(std::ceil(half_width));
  require_band(area / (h * h), double((hi - lo).length()), h, reach);
}

// OpenVDB's transform for cubic voxels of size h; OpenVDB refuses scales it cannot invert (a voxel
// of 1e-5 mm: "Non-zero scale values required"), which is the user's voxel size, not a bug.
openvdb::math::Transform::Ptr voxel_transform(double h) {
  try {
    return openvdb::math::Transform::createLinearTransform(h);
  } catch (const openvdb::ArithmeticError&) {
    throw InputError("volume", "voxel_size",
                     fmt::format("a voxel size OpenVDB can scale to expected, got {:.3g}", h));
  }
}

// A field's value at a world position: iso - value, negative inside. One per task.
using Sample = std::function<float(const openvdb::Vec3d&)>;

// The distances across a band whose active voxels hold the field (negative inside), in place.
// The voxels next to the zero crossing (a face neighbour in the band on the other side) start
// from the distance to the plane through their axis crossings (as fast marching starts, and
// OpenVDB's FastSweeping::initSdf) or, where the field is smooth, its value over its gradient,
// whichever is smaller (the axis crossings overestimate where the surface is oblique to the axes:
// 0.27 voxel on a ball of 17; on a mask's 0/1 steps the gradient's is the larger). The others take
// the Godunov upwind solution of the eikonal equation from their face neighbours in the band, by
// Jacobi iterations over the band's leaves: each iteration reads only the last one's values, so
// the result does not depend on the threads. A distance of d voxels is final after d·√3 + 1
// iterations (each step of the update adds at least a voxel over √3), so `half_width` voxels need
// that many; what is farther is above the half width and trimmed. A voxel outside the band is
// unknown, not across the surface (FastSweeping read the background there, and the band's inner
// edge started a distance of its own). False when nothing crosses zero.
//
// This replaces OpenVDB's FastSweeping for the band (docs/volumes.md, "Level sets"): its eight
// sweeps read through value accessors voxel by voxel and were two fifths of a grid deformation.
bool sweep_band(openvdb::FloatGrid& grid, double half_width) {
  using Leaf = openvdb::FloatTree::LeafNodeType;
  constexpr float kFar = std::numeric_limits<float>::max();
  const float h = float(grid.voxelSize()[0]);
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(grid.tree(), 1);  // one auxiliary buffer
  const std::size_t n = leaves.leafCount();
  std::vector<Leaf::NodeMaskType> fixed(n);
  // Each leaf's six face neighbours, by their index in `leaves` (kNone: no leaf, no band there).
  static constexpr std::array<std::array<int, 3>, 6> kFace{
      {{-1, 0, 0}, {1, 0, 0}, {0, -1, 0}, {0, 1, 0}, {0, 0, -1}, {0, 0, 1}}};
  constexpr std::size_t kNone = ~std::size_t(0);
  std::vector<std::array<std::size_t, 6>> around(n);
  {
    std::unordered_map<const Leaf*, std::size_t> index;
    for (std::size_t l = 0; l < n; ++l) index.emplace(&leaves.leaf(l), l);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t l) {
      const openvdb::Coord o = leaves.leaf(l).origin();
      for (std::size_t f = 0; f < 6; ++f) {
        const Leaf* in =
            grid.tree().probeConstLeaf(o.offsetBy(8 * kFace[f][0], 8 * kFace[f][1], 8 * kFace[f][2]));
        around[l][f] = in ? index.at(in) : kNone;
      }
    });
  }
  // A leaf's values and value mask, and its six face neighbours' ([6]: the leaf itself; null: no
  // leaf there). Read once a leaf an iteration: the buffers swap between iterations, and a read
  // through LeafBuffer's operator[] checks for out-of-core data every time.
  struct Around {
    std::array<const float*, 7> values{};
    std::array<const Leaf::NodeMaskType*, 7> mask{};
  };
  auto around_of = [&](std::size_t l, const Leaf& leaf) {
    Around a;
    for (std::size_t f = 0; f < 7; ++f)
      if (const Leaf* in = f == 6 ? &leaf : around[l][f] == kNone ? nullptr : &leaves.leaf(around[l][f]))
        a.values[f] = in->buffer().data(), a.mask[f] = &in->getValueMask();
    return a;
  };
  // The last iteration's value one step along face f from voxel v (local coordinates c); `far`
  // outside the band. A leaf's voxel (x, y, z) is at offset 64x + 8y + z.
  static_assert(Leaf::LOG2DIM == 3, "leaves of 8³ voxels");
  static constexpr std::array<int, 3> kStride{64, 8, 1};
  auto neighbour = [](const Around& a, openvdb::Index v, const openvdb::Coord& c, std::size_t f, float far) {
    const std::size_t axis = f >> 1;
    const bool up = (f & 1) != 0;
    const bool beyond = up ? c[int(axis)] == 7 : c[int(axis)] == 0;
    const std::size_t in = beyond ? f : 6;
    if (!a.values[in]) return far;
    const auto off = openvdb::Index(int(v) + (beyond ? (up ? -7 : 7) : (up ? 1 : -1)) * kStride[axis]);
    return a.mask[in]->isOn(off) ? a.values[in][off] : far;
  };
  std::atomic<bool> crossing{false};
  leaves.foreach ([&](Leaf& leaf, std::size_t l) {
    const Around a = around_of(l, leaf);
    const float* in = a.values[6];
    float* out = leaves.getBuffer(l, 1).data();
    for (openvdb::Index v = 0; v < Leaf::SIZE; ++v) {
      const float value = in[v];
      const bool above = value > 0;
      out[v] = above ? kFar : -kFar;
      if (!a.mask[6]->isOn(v)) continue;
      const openvdb::Coord c = Leaf::offsetToLocalCoord(v);
      std::array<float, 6> nb;
      bool across = false;
      for (std::size_t f = 0; f < 6; ++f) {
        nb[f] = neighbour(a, v, c, f, above ? kFar : -kFar);
        across |= (nb[f] > 0) != above;
      }
      if (!across) continue;
      fixed[l].setOn(v);
      crossing = true;
      if (value == 0) {
        out[v] = 0;
        continue;
      }
      float sum = 0;
      for (std::size_t axis = 0; axis < 3; ++axis) {
        float t = kFar;
        for (std::size_t f = 2 * axis; f < 2 * axis + 2; ++f)
          if ((nb[f] > 0) != above) t = std::min(t, std::abs(value / (value - nb[f])));
        if (t < kFar) sum += 1 / (t * t);
      }
      float d = h / std::sqrt(sum);
      bool smooth = true;  // the gradient needs all six neighbours in the band
      for (float x : nb) smooth &= std::abs(x) < kFar;
      if (smooth) {
        const openvdb::Vec3f g(nb[1] - nb[0], nb[3] - nb[2], nb[5] - nb[4]);
        if (const float slope = 0.5f * g.length(); slope > 0) d = std::min(d, std::abs(value) / slope * h);
      }
      out[v] = above ? d : -d;
    }
  });
  leaves.swapLeafBuffer(1);
  if (!crossing) return false;
  const int iterations = int(std::ceil(half_width * std::sqrt(3.0))) + 1;
  // A voxel is updated only where a face neighbour moved in the last iteration (the fixed voxels
  // before the first): otherwise its update reads what it read last time, and gives what it holds
  // (the result is the same). The moved voxels are a bit mask a leaf, spread to their face
  // neighbours a 64-bit word (an x slice of 8 × 8) at a time, across the leaf's faces too.
  using Mask = Leaf::NodeMaskType;
  using Word = std::uint64_t;
  static_assert(Mask::WORD_COUNT == 8, "a 64-bit word an x slice");
  std::vector<Mask> moved_last = fixed, moved(n);
  auto spread = [&](std::size_t l) {
    const Mask& own = moved_last[l];
    auto beside = [&](std::size_t f, openvdb::Index x) {
      return around[l][f] == kNone ? Word(0) : moved_last[around[l][f]].template getWord<Word>(x);
    };
    constexpr Word kNotZ0 = 0xFEFEFEFEFEFEFEFEull, kNotZ7 = 0x7F7F7F7F7F7F7F7Full;
    constexpr Word kZ0 = 0x0101010101010101ull, kZ7 = 0x8080808080808080ull;
    Mask out;
    for (openvdb::Index x = 0; x < 8; ++x) {
      const Word w = own.template getWord<Word>(x);
      Word d = (x > 0 ? own.template getWord<Word>(x - 1) : beside(0, 7)) |
               (x < 7 ? own.template getWord<Word>(x + 1) : beside(1, 0));
      d |= (w << 8) | (w >> 8) | (beside(2, x) >> 56) | (beside(3, x) << 56);  // y: 8 bits a row
      d |= ((w << 1) & kNotZ0) | ((w >> 1) & kNotZ7) | ((beside(4, x) & kZ7) >> 7) |
           ((beside(5, x) & kZ0) << 7);
      out.template getWord<Word>(x) = d;
    }
    return out;
  };
  for (int it = 0; it < iterations; ++it) {
    std::atomic<bool> changed{false};
    leaves.foreach ([&](Leaf& leaf, std::size_t l) {
      const Around a = around_of(l, leaf);
      const float* in = a.values[6];
      float* out = leaves.getBuffer(l, 1).data();
      std::copy(in, in + Leaf::SIZE, out);
      moved[l].setOff();
      Mask todo = spread(l);
      todo &= *a.mask[6];
      todo -= fixed[l];
      for (auto on = todo.beginOn(); on; ++on) {
        const openvdb::Index v = on.pos();
        // The neighbours' values straight from the buffers: every voxel outside the band holds
        // ±kFar since the start (above), so only a missing leaf needs a test.
        std::array<float, 3> m;
        for (std::size_t axis = 0; axis < 3; ++axis) {
          const auto stride = openvdb::Index(kStride[axis]);
          const openvdb::Index c = (v / stride) & 7;
          const float* below = a.values[2 * axis];
          const float* above = a.values[2 * axis + 1];
          const float lo = c > 0 ? in[v - stride] : below ? below[v + 7 * stride] : kFar;
          const float hi = c < 7 ? in[v + stride] : above ? above[v - 7 * stride] : kFar;
          m[axis] = std::min(std::abs(lo), std::abs(hi));
        }
        // Sorted by three compare-exchanges as minima and maxima, without branches (std::sort's
        // insertion sort was a call a voxel, and swaps a mispredicted branch in two).
        {
          const float low = std::min(m[0], m[1]), high = std::max(m[0], m[1]);
          const float middle = std::min(high, m[2]);
          m[2] = std::max(high, m[2]);
          m[0] = std::min(low, middle), m[1] = std::max(low, middle);
        }
        if (!(m[0] < kFar)) continue;
        float u = m[0] + h;
        if (u > m[1]) {
          u = 0.5f * (m[0] + m[1] + std::sqrt(std::max(0.0f, 2 * h * h - (m[0] - m[1]) * (m[0] - m[1]))));
          if (u > m[2]) {
            const float s = m[0] + m[1] + m[2], q = m[0] * m[0] + m[1] * m[1] + m[2] * m[2];
            u = (s + std::sqrt(std::max(0.0f, s * s - 3 * (q - h * h)))) / 3;
          }
        }
        if (u < std::abs(in[v])) {
          out[v] = in[v] > 0 ? u : -u;
          moved[l].setOn(v);
        }
      }
      if (!moved[l].isOff()) changed = true;
    });
    leaves.swapLeafBuffer(1);
    if (!changed) break;
    std::swap(moved, moved_last);
  }
  return true;
}

// `field` (negative inside, its active voxels the band) swept into distance in place, the band
// trimmed to `half_width` voxels and the tiles flood-filled; an empty level set when nothing
// crosses zero.
LevelSet swept_band(const openvdb::FloatGrid::Ptr& field, double half_width) {
  const float background = float(half_width * field->voxelSize()[0]);
  if (!sweep_band(*field, half_width))
    return LevelSet(std::make_unique<LevelSet::Impl>(LevelSet::Impl{openvdb::FloatGrid::create(background)}));
  auto impl = std::make_unique<LevelSet::Impl>();
  impl->grid = field;  // swept in place, on its own transform
  // The band: |distance| below half_width voxels. What the sweep did not reach (a seed's band with
  // no crossing in it) keeps its field's sign at the background. A leaf left with no band voxel
  // takes its band voxels' side whole: the flood fill would take a leaf without active voxels
  // from its first voxel, which may lie outside the band and hold the field's background (a
  // leaf at the band's inner edge then turned outside: a pocket in the structure).
  openvdb::tree::LeafManager<openvdb::FloatTree> band(impl->grid->tree());
  band.foreach ([&](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
    std::size_t inside = 0, outside = 0;
    for (openvdb::Index n = 0; n < leaf.SIZE; ++n)
      if (const float d = leaf.getValue(n); leaf.isValueOn(n) && !(std::abs(d) < background)) {
        leaf.setValueOff(n, d < 0 ? -background : background);
        ++(d < 0 ? inside : outside);
      }
    if (leaf.isEmpty() && inside + outside > 0) leaf.fill(inside > outside ? -background : background, false);
  });
  impl->grid->tree().root().setBackground(background, false);
  openvdb::tools::signedFloodFill(impl->grid->tree());
  openvdb::tools::pruneLevelSet(impl->grid->tree());
  impl->grid->setGridClass(openvdb::GRID_LEVEL_SET);
  return LevelSet(std::move(impl));
}

// The narrow band straight from the field (docs/volumes.md, "Level sets"): the cubic voxels within
// `reach` voxels (L-infinity) of `seeds` take the field's value, sweep_band solves the distance
// out from the voxels next to the zero crossing (their distance interpolated along the axes, as
// in fast marching), the band is trimmed to `half_width` voxels and the tiles are
// flood-filled. Every voxel keeps the field's sign, so enclosed cavities stay hollow. A field
// sampled on the band's own voxels (`same_voxels`, the grid deformation's) is read leaf by leaf.
LevelSet band_level_set(const std::vector<openvdb::Coord>& seeds, int reach,
                        const std::function<Sample()>& make_sample,
                        const openvdb::math::Transform::Ptr& xform, double half_width,
                        const openvdb::FloatGrid* same_voxels = nullptr) {
  const double h = xform->voxelSize()[0];
  const float background = float(half_width * h);
  auto field = openvdb::FloatGrid::create(background);
  field->setTransform(xform);
  field->setGridClass(openvdb::GRID_LEVEL_SET);
  if (seeds.empty()) return LevelSet(std::make_unique<LevelSet::Impl>(LevelSet::Impl{field}));
  {
    openvdb::MaskGrid band;
    auto acc = band.getAccessor();
    for (const auto& c : seeds) acc.setValueOn(c);
    openvdb::tools::dilateActiveValues(band.tree(), reach, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                       openvdb::tools::IGNORE_TILES);
    field->tree().topologyUnion(band.tree());
  }
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(field->tree());
  leaves.foreach ([&](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
    // A field on the band's own voxels: its leaf at the same place, read as it is.
    if (const auto* from = same_voxels ? same_voxels->tree().probeConstLeaf(leaf.origin()) : nullptr) {
      const float* values = from->buffer().data();
      for (auto it = leaf.beginValueOn(); it; ++it) it.setValue(values[it.pos()]);
      return;
    }
    const Sample f = make_sample();
    for (auto it = leaf.beginValueOn(); it; ++it) it.setValue(f(xform->indexToWorld(it.getCoord())));
  });
  return swept_band(field, half_width);
}

// The reach (L-infinity, in voxels of size h) that covers a band of half_width voxels around a
// surface whose every point lies within `spread` world units of a seed's centre, the seeds rounded
// to the nearest voxel. When the seeds are the level set's own voxels (`aligned`), every point of
// the surface lies in a cell one of whose corners is a seed: within one voxel along each axis.
int band_reach(double half_width, double spread, double h, bool aligned) {
  return aligned ? int(std::ceil(half_width)) + 1 : int(std::ceil(half_width + spread / h + 0.5));
}

}  // namespace

LevelSet level_set_from_volume(const Volume& volume, double iso, const LevelSetOptions& options,
                               std::optional<Region> region) {
  ensure_openvdb();
  const auto& g = volume.geometry;
  const Region r = region.value_or(Region{{0, 0, 0}, {g.dims[0] - 1, g.dims[1] - 1, g.dims[2] - 1}});
  const auto [lo, hi] = volume.range();
  // Outside the region counts as outside: a value below iso. One voxel of margin, so a structure
  // touching the region's border is closed there.
  const double outside = std::min(lo, iso) - std::max(1.0, hi - lo);
  const std::array<int, 3> a{r.first[0] - 1, r.first[1] - 1, r.first[2] - 1};
  const std::array<int, 3> b{r.second[0] + 1, r.second[1] + 1, r.second[2] + 1};
  auto inside = [&](int i, int j, int k) {
    return i >= r.first[0] && j >= r.first[1] && k >= r.first[2] && i <= r.second[0] && j <= r.second[1] &&
           k <= r.second[2] && volume.at(i, j, k) >= iso;
  };
  const double h = options.voxel_size > 0 ? options.voxel_size : g.spacing.minCoeff();
  // Cubic voxels in the volume's own placement (origin and direction cosines): on isotropic
  // voxels of the default size they are the volume's voxels, so the band samples the values
  // themselves. On a grid offset by half a voxel the samples are averages of eight, and the 0.5
  // level of a thin tube's mask came out a quarter voxel thinner.
  VolumeGeometry cubic = g;
  cubic.spacing = Vec3::Constant(h);
  openvdb::math::Transform::Ptr xform;
  try {
    voxel_transform(h);
    xform = openvdb_transform(cubic);
  } catch (const openvdb::ArithmeticError&) {
    throw InputError("volume", "voxel_size",
                     fmt::format("a voxel size OpenVDB can scale to expected, got {:.3g}", h));
  }
  // The crossing voxels: those with a face neighbour on the other side of iso. Every point of the
  // trilinear field's iso-surface lies in a cell with a crossing edge, within a cell's diagonal of
  // one of them.
  const Eigen::Matrix3d to_world = g.index_to_world_matrix();
  std::vector<std::vector<openvdb::Coord>> per_slab(std::size_t(b[2] - a[2] + 1));
  tbb::parallel_for(a[2], b[2] + 1, [&](int k) {
    auto& out = per_slab[std::size_t(k - a[2])];
    for (int j = a[1]; j <= b[1]; ++j)
      for (int i = a[0]; i <= b[0]; ++i) {
        const bool in = inside(i, j, k);
        if ((i > a[0] && inside(i - 1, j, k) != in) || (i < b[0] && inside(i + 1, j, k) != in) ||
            (j > a[1] && inside(i, j - 1, k) != in) || (j < b[1] && inside(i, j + 1, k) != in) ||
            (k > a[2] && inside(i, j, k - 1) != in) || (k < b[2] && inside(i, j, k + 1) != in)) {
          const Vec3 w = g.origin + to_world * Vec3(i, j, k);
          out.push_back(xform->worldToIndexCellCentered(openvdb::Vec3d(w.x(), w.y(), w.z())));
        }
      }
  });
  std::vector<openvdb::Coord> seeds;
  for (auto& slab : per_slab) seeds.insert(seeds.end(), slab.begin(), slab.end()), slab = {};
  const double spread = g.spacing.norm();
  const bool aligned = (g.spacing - cubic.spacing).cwiseAbs().maxCoeff() <= 1e-9 * h;
  const int reach = band_reach(options.half_width, spread, h, aligned);
  require_band(double(seeds.size()) * std::pow(std::max(1.0, spread / h), 2.0),
               (to_world * Vec3(b[0] - a[0], b[1] - a[1], b[2] - a[2])).norm(), h, reach);
  const Eigen::Matrix3d to_index = to_world.inverse();
  auto make_sample = [&]() -> Sample {
    return [&](const openvdb::Vec3d& w) {
      const Vec3 p = to_index * (Vec3(w.x(), w.y(), w.z()) - g.origin);
      // Trilinear within the region's margin, `outside` beyond it.
      const int i0 = int(std::floor(p.x())), j0 = int(std::floor(p.y())), k0 = int(std::floor(p.z()));
      const double fx = p.x() - i0, fy = p.y() - j0, fz = p.z() - k0;
      double v = 0;
      for (int c = 0; c < 8; ++c) {
        const int i = i0 + (c & 1), j = j0 + ((c >> 1) & 1), k = k0 + ((c >> 2) & 1);
        const bool in_region = i >= r.first[0] && j >= r.first[1] && k >= r.first[2] && i <= r.second[0] &&
                               j <= r.second[1] && k <= r.second[2];
        const double weight =
            (c & 1 ? fx : 1 - fx) * ((c >> 1) & 1 ? fy : 1 - fy) * ((c >> 2) & 1 ? fz : 1 - fz);
        if (weight != 0) v += weight * (in_region ? volume.at(i, j, k) : outside);
      }
      return float(iso - v);
    };
  };
  LevelSet out = band_level_set(seeds, reach, make_sample, xform, options.half_width);
  out.set_name("structure");
  if (options.smoothing > 0) {
    // Constrained smoothing (docs/volumes.md, "Smoothing"): Gaussian passes over the band's
    // distances, each kept within half a voxel of the unsmoothed one, so the surface stays inside
    // the voxels' staircase. Unconstrained, one pass shrank a tube 2.5 voxels in radius to half a
    // voxel.
    openvdb::FloatGrid& grid = *out.impl().grid;
    const openvdb::FloatGrid::Ptr raw = grid.deepCopy();
    openvdb::tools::Filter<openvdb::FloatGrid> filter(grid);
    filter.gaussian(1, options.smoothing);
    const float tolerance = 0.5f * static_cast<float>(h);
    openvdb::tree::LeafManager<openvdb::FloatTree> leaves(grid.tree());
    leaves.foreach ([&](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
      const auto accessor = raw->getConstAccessor();
      for (auto it = leaf.beginValueOn(); it; ++it) {
        const float unsmoothed = accessor.getValue(it.getCoord());
        it.setValue(std::clamp(*it, unsmoothed - tolerance, unsmoothed + tolerance));
      }
    });
  }
  return out;
}

LevelSet level_set_from_field(const openvdb::FloatGrid& field, double h, double half_width) {
  ensure_openvdb();
  const auto xform = voxel_transform(h);
  // The crossing voxels of the field's active voxels (inactive ones hold the background's side).
  using Leaf = openvdb::FloatTree::LeafNodeType;
  std::vector<const Leaf*> leaves;
  leaves.reserve(field.tree().leafCount());
  for (auto it = field.tree().cbeginLeaf(); it; ++it) leaves.push_back(it.getLeaf());
  std::vector<std::vector<openvdb::Coord>> per_leaf(leaves.size());
  // Leaf by leaf: a voxel's neighbours from its own buffer or a face neighbour's (a lookup through
  // an accessor for each of six neighbours was a tenth of a grid deformation).
  static_assert(Leaf::LOG2DIM == 3, "leaves of 8³ voxels");
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, leaves.size(), 16), [&](const auto& range) {
    const auto acc = field.getConstAccessor();
    for (std::size_t n = range.begin(); n != range.end(); ++n) {
      const Leaf& leaf = *leaves[n];
      const float* values = leaf.buffer().data();
      std::array<const float*, 6> beside{};  // -x, +x, -y, +y, -z, +z; null: no leaf (a tile)
      for (int f = 0; f < 6; ++f) {
        openvdb::Coord o = leaf.origin();
        o[f >> 1] += (f & 1) ? 8 : -8;
        if (const Leaf* b = acc.probeConstLeaf(o)) beside[std::size_t(f)] = b->buffer().data();
      }
      for (auto it = leaf.cbeginValueOn(); it; ++it) {
        const openvdb::Index v = it.pos();
        const bool in = values[v] < 0;
        bool crossing = false;
        for (int axis = 0; axis < 3 && !crossing; ++axis) {
          const auto stride = openvdb::Index(64 >> (3 * axis));  // x, y, z: 64, 8, 1
          const openvdb::Index c = (v / stride) & 7;
          for (int up = 0; up < 2 && !crossing; ++up) {
            float value;
            if (up ? c < 7 : c > 0) {
              value = values[up ? v + stride : v - stride];
            } else if (const float* b = beside[std::size_t(2 * axis + up)]) {
              value = b[up ? v - 7 * stride : v + 7 * stride];
            } else {
              openvdb::Coord d = it.getCoord();
              d[axis] += up ? 1 : -1;
              value = acc.getValue(d);
            }
            crossing = (value < 0) != in;
          }
        }
        if (crossing)
          per_leaf[n].push_back(
              xform->worldToIndexCellCentered(field.transform().indexToWorld(it.getCoord())));
      }
    }
  });
  std::vector<openvdb::Coord> seeds;
  for (auto& leaf : per_leaf) seeds.insert(seeds.end(), leaf.begin(), leaf.end()), leaf = {};
  const openvdb::Vec3d spacing = field.transform().voxelSize();
  const double spread = spacing.length();
  // A field sampled on the level set's own voxels (the grid deformation's) needs the narrower
  // reach: 4 voxels instead of 6 at half width 3, half the band's voxels to sample and sweep.
  const bool aligned = field.transform() == *xform;
  const int reach = band_reach(half_width, spread, h, aligned);
  const openvdb::CoordBBox box = field.evalActiveVoxelBoundingBox();
  require_band(
      double(seeds.size()) * std::pow(std::max(1.0, spread / h), 2.0),
      (field.transform().indexToWorld(box.max()) - field.transform().indexToWorld(box.min())).length(), h,
      reach);
  auto make_sample = [&]() -> Sample {
    auto accessor = std::make_shared<openvdb::FloatGrid::ConstAccessor>(field.getConstAccessor());
    auto sampler = std::make_shared<
        openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler>>(
        *accessor, field.transform());
    if (aligned)  // the band's voxels are the field's: read, not interpolated
      return [accessor, &field](const openvdb::Vec3d& w) {
        return accessor->getValue(field.transform().worldToIndexCellCentered(w));
      };
    return [accessor, sampler](const openvdb::Vec3d& w) { return sampler->wsSample(w); };
  };
  return band_level_set(seeds, reach, make_sample, xform, half_width, aligned ? &field : nullptr);
}

LevelSet level_set_in_place(openvdb::FloatGrid::Ptr field, double half_width) {
  ensure_openvdb();
  return swept_band(field, half_width);
}

LevelSet level_set_from_mesh(const TriangleMesh& mesh, double voxel_size, const std::string& source,
                             double half_width) {
  ensure_openvdb();
  if (!(voxel_size > 0)) throw InputError(source, "voxel_size", "a voxel size > 0 expected");
  openvdb::math::Transform::Ptr xform;
  try {
    xform = voxel_transform(voxel_size);
  } catch (const InputError& e) {
    throw e.with_source(source);
  }
  std::vector<openvdb::Vec3s> points;
  points.reserve(mesh.positions.size());
  for (const Vec3& p : mesh.positions)
    points.emplace_back(float(p.x()), float(p.y()), float(p.z()));  // world
  std::vector<openvdb::Vec3I> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const auto& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  try {
    require_mesh_band(points, triangles, voxel_size, half_width);
  } catch (const InputError& e) {
    throw e.with_source(source);
  }
  auto impl = std::make_unique<LevelSet::Impl>();
  impl->grid =
      openvdb::tools::meshToLevelSet<openvdb::FloatGrid>(*xform, points, triangles, float(half_width));
  if (impl->grid->activeVoxelCount() == 0)
    throw InputError(source, "mesh", "a closed surface larger than a voxel expected");
  impl->grid->setName("mesh");
  return LevelSet(std::move(impl));
}

LevelSet level_set_from_mask(const Volume& mask, const LevelSetOptions& options) {
  const auto bounds = mask_bounds(mask);
  if (!bounds) throw InputError("mask", "mask", "no voxel selected; nothing to mesh");
  return level_set_from_volume(mask, 0.5, options, bounds);
}

void smooth_level_set_near(LevelSet& level_set, const Volume& region, int passes, int reach) {
  if (passes <= 0) return;
  // The filter's alpha: 1 on the region dilated by `reach` voxels, 0 elsewhere; OpenVDB samples it
  // trilinearly (in world space, so the grids need not match) and eases it with a smooth step.
  auto alpha = openvdb::FloatGrid::create(0.0f);
  alpha->setTransform(openvdb_transform(region.geometry));
  {
    auto acc = alpha->getAccessor();
    const auto& d = region.geometry.dims;
    for (int k = 0; k < d[2]; ++k)
      for (int j = 0; j < d[1]; ++j)
        for (int i = 0; i < d[0]; ++i)
          if (region.at(i, j, k) != 0) acc.setValue(openvdb::Coord(i, j, k), 1.0f);
  }
  if (alpha->activeVoxelCount() == 0) return;
  openvdb::tools::dilateActiveValues(alpha->tree(), reach, openvdb::tools::NN_FACE_EDGE_VERTEX,
                                     openvdb::tools::IGNORE_TILES);
  for (auto it = alpha->beginValueOn(); it; ++it) it.setValue(1.0f);
  openvdb::tools::LevelSetFilter<openvdb::FloatGrid, openvdb::FloatGrid> filter(*level_set.impl().grid);
  for (int pass = 0; pass < passes; ++pass) filter.gaussian(1, alpha.get());
}

TriangleMesh mesh_level_set(const LevelSet& level_set, double adaptivity) {
  const auto& grid = *level_set.impl().grid;
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(grid, points, triangles, quads, 0.0, std::clamp(adaptivity, 0.0, 1.0), true);
  TriangleMesh mesh;
  mesh.positions.reserve(points.size());
  for (const auto& p : points) mesh.positions.emplace_back(p.x(), p.y(), p.z());
  mesh.triangles.reserve(triangles.size() + 2 * quads.size());
  for (const auto& t : triangles) mesh.triangles.push_back({int(t[0]), int(t[1]), int(t[2])});
  for (const auto& q : quads) {
    mesh.triangles.push_back({int(q[0]), int(q[1]), int(q[2])});
    mesh.triangles.push_back({int(q[0]), int(q[2]), int(q[3])});
  }
  // OpenVDB winds its polygons clockwise seen from outside; ours are counter-clockwise.
  if (signed_volume(mesh) < 0)
    for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
  // Normals: the normalized gradient of the signed distance, by central differences.
  mesh.normals.resize(mesh.positions.size());
  const double d = 0.5 * grid.voxelSize()[0];
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, mesh.positions.size(), 4096), [&](const auto& range) {
    const auto accessor = grid.getConstAccessor();  // one per task; the sampler keeps a reference
    openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler> s(
        accessor, grid.transform());
    for (std::size_t v = range.begin(); v != range.end(); ++v) {
      const Vec3& p = mesh.positions[v];
      auto at = [&](double x, double y, double z) { return double(s.wsSample(openvdb::Vec3d(x, y, z))); };
      Vec3 n(at(p.x() + d, p.y(), p.z()) - at(p.x() - d, p.y(), p.z()),
             at(p.x(), p.y() + d, p.z()) - at(p.x(), p.y() - d, p.z()),
             at(p.x(), p.y(), p.z() + d) - at(p.x(), p.y(), p.z() - d));
      mesh.normals[v] = n.norm() > 0 ? Vec3(n.normalized()) : Vec3(0, 0, 1);
    }
  });
  return mesh;
}

}  // namespace serpentine
