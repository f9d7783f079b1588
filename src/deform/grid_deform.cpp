// SPDX-License-Identifier: GPL-3.0-or-later
// The sweep deformation of a VDB level set by inverse mapping, and surface-to-surface distances.
#include <openvdb/openvdb.h>
#include <openvdb/tools/Interpolation.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>

#include "serpentine/deform/deform.h"
#include "serpentine/volume/openvdb_support.h"

namespace serpentine {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

/// OpenVDB's BoxSampler at index-space point `x`: the same eight values and the same arithmetic,
/// the values read from one leaf's buffer where they lie in one (7 in 8 along each axis), instead
/// of eight lookups through the accessor (half of a sampled voxel's time went to them).
float trilinear(const openvdb::FloatGrid::ConstAccessor& accessor, const openvdb::Vec3d& x) {
  using Leaf = openvdb::FloatTree::LeafNodeType;
  static_assert(Leaf::LOG2DIM == 3, "leaves of 8³ voxels");
  const openvdb::Vec3i i = openvdb::tools::local_util::floorVec3(x);
  const openvdb::Vec3R uvw = x - i;
  const openvdb::Coord ijk(i);
  float data[2][2][2];
  const Leaf* leaf =
      (ijk.x() & 7) < 7 && (ijk.y() & 7) < 7 && (ijk.z() & 7) < 7 ? accessor.probeConstLeaf(ijk) : nullptr;
  if (leaf) {
    const float* v = leaf->buffer().data() + Leaf::coordToOffset(ijk);
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b)
        for (int c = 0; c < 2; ++c) data[a][b][c] = v[64 * a + 8 * b + c];
  } else {
    openvdb::tools::BoxSampler::getValues(data, accessor, ijk);
  }
  return openvdb::tools::BoxSampler::trilinearInterpolation(data, uvw);
}

}  // namespace

GridDeformOptions grid_options_for(const SweepMap& map, const RadialProfile& profile, double voxel_size) {
  GridDeformOptions o;
  const double band = 4 * voxel_size;
  // The largest cross-section scale along the structure's stretch of the target.
  double scale = 0;
  const double a = map.to_target(profile.s_min), b = map.to_target(profile.s_max);
  for (int i = 0; i <= 200; ++i) scale = std::max(scale, map.scale_at(a + (b - a) * i / 200));
  o.reach = profile.r_max * scale + band;
  // Past the structure's ends the band is swept in place when the visited voxels reach half_width
  // + 1 voxels past its surface in space. On the inside of a bend of curvature κ, at a distance r
  // from the curve, a margin Δs along the curve is only Δs·(1 - κr) in space: the margin is
  // widened by that factor, and where a bend at an end is too tight (1 - κr under a quarter) the
  // band is dilated from the crossings instead.
  const double r = profile.r_max * scale;
  double curvature = 0;
  for (const double end : {a, b})
    for (int i = 0; i <= 64; ++i) {
      const double st = end == a ? a - 4 * band * i / 64 : b + 4 * band * i / 64;
      curvature = std::max(curvature, 1 / map.target().radius_of_curvature(st));
    }
  const double shrink = 1 - curvature * r;
  o.covers_band = shrink >= 0.25 && o.half_width + 1 <= band / voxel_size;
  const double margin = o.covers_band ? band / shrink : band;
  o.s_min = a - margin;
  o.s_max = b + margin;
  return o;
}

LevelSet sweep_level_set(const SweepCurve& target, const std::function<LocalField()>& make_field, double h,
                         double half_width, const GridDeformOptions& options, GridDeformStats* stats) {
  ensure_openvdb();
  const auto t0 = Clock::now();
  const float background = float(half_width * h);
  auto field = openvdb::FloatGrid::create(background);
  field->setTransform(openvdb::math::Transform::createLinearTransform(h));
  const auto& xform = field->transform();

  // The leaf nodes that balls of radius `reach` along the target's visited stretch touch.
  std::vector<openvdb::Coord> origins;
  openvdb::CoordBBox last_box;  // the previous sample's leaves (neighbours mostly share them)
  for (double s = options.s_min; s <= options.s_max + h; s += h) {
    const Vec3 c = target.at(std::min(s, options.s_max)).origin;
    const openvdb::Coord lo = xform.worldToIndexCellCentered(
        openvdb::Vec3d(c.x() - options.reach, c.y() - options.reach, c.z() - options.reach));
    const openvdb::Coord hi = xform.worldToIndexCellCentered(
        openvdb::Vec3d(c.x() + options.reach, c.y() + options.reach, c.z() + options.reach));
    const openvdb::CoordBBox box(openvdb::Coord(lo.x() & ~7, lo.y() & ~7, lo.z() & ~7),
                                 openvdb::Coord(hi.x() & ~7, hi.y() & ~7, hi.z() & ~7));
    if (box == last_box) continue;
    last_box = box;
    for (int k = box.min().z(); k <= box.max().z(); k += 8)
      for (int j = box.min().y(); j <= box.max().y(); j += 8)
        for (int i = box.min().x(); i <= box.max().x(); i += 8) origins.emplace_back(i, j, k);
  }
  std::sort(origins.begin(), origins.end());
  origins.erase(std::unique(origins.begin(), origins.end()), origins.end());

  const Vec3 first = target.at(0).origin, last = target.at(target.length()).origin;
  const double beyond = std::max({0.0, -options.s_min, options.s_max - target.length()});
  using Leaf = openvdb::FloatTree::LeafNodeType;
  std::vector<Leaf*> leaves(origins.size(), nullptr);
  std::atomic<std::size_t> sampled{0};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, origins.size(), 16), [&](const auto& range) {
    const LocalField value_at = make_field();
    std::size_t count = 0;
    for (std::size_t n = range.begin(); n != range.end(); ++n) {
      std::unique_ptr<Leaf> leaf;  // made at its first voxel in reach
      // The target's samples that can be nearest to a voxel of this leaf within reach.
      const openvdb::Vec3d c = xform.indexToWorld(origins[n].asVec3d() + openvdb::Vec3d(3.5));
      const double half_diagonal = 3.5 * std::sqrt(3.0) * h;
      // Past the curve's ends the structure continues along the end tangents, farther from the
      // end sample than `reach`.
      const Vec3 centre(c.x(), c.y(), c.z());
      const bool near_end =
          std::min((centre - first).norm(), (centre - last).norm()) < options.reach + half_diagonal + beyond;
      const double reach = options.reach + (near_end ? beyond : 0.0) + target.step();
      SweepCurve::Neighbourhood near = target.neighbourhood(centre, reach + half_diagonal, half_diagonal);
      if (near.candidates.empty()) continue;
      // By blocks of 4³ voxels: a block whose centre has no sample within the reach and the
      // block's half diagonal has no voxel in reach, and is passed over whole (two thirds of the
      // voxels asked were out of reach, each a descent to find it). Its centre lies within the
      // leaf's spread, and the samples within that distance of it within the neighbourhood's.
      const double block_half_diagonal = 1.5 * std::sqrt(3.0) * h;
      for (int b = 0; b < 8; ++b) {
        const openvdb::Coord corner = origins[n].offsetBy(4 * (b >> 2), 4 * ((b >> 1) & 1), 4 * (b & 1));
        const openvdb::Vec3d bc = xform.indexToWorld(corner.asVec3d() + openvdb::Vec3d(1.5));
        if (!target.local(Vec3(bc.x(), bc.y(), bc.z()), near, reach + block_half_diagonal)) continue;
        for (int k = 0; k < 64; ++k) {
          const openvdb::Coord ijk = corner.offsetBy(k >> 4, (k >> 2) & 3, k & 3);
          const openvdb::Vec3d w = xform.indexToWorld(ijk);
          const std::optional<Vec3> local = target.local(Vec3(w.x(), w.y(), w.z()), near, reach);
          if (!local) continue;
          const Vec3& l = *local;
          if (l.x() < options.s_min || l.x() > options.s_max ||
              l.y() * l.y() + l.z() * l.z() > options.reach * options.reach)  // not hypot: glibc's is slow
            continue;
          double value = value_at(l);
          if (options.clip)
            value = std::max({value, options.clip->first - l.x(), l.x() - options.clip->second});
          if (!leaf) leaf = std::make_unique<Leaf>(origins[n], background, false);
          leaf->setValueOn(ijk, float(std::clamp(value, -double(background), double(background))));
          ++count;
        }
      }
      if (leaf) leaves[n] = leaf.release();
    }
    sampled += count;
  });
  for (Leaf* leaf : leaves)
    if (leaf) field->tree().addLeaf(leaf);
  const double sample_s = since(t0);
  const auto t1 = Clock::now();
  LevelSet out = options.covers_band ? level_set_in_place(field, options.half_width)
                                     : level_set_from_field(*field, h, options.half_width);
  if (stats) {
    stats->leaves = origins.size();
    stats->voxels = sampled;
    stats->sample_seconds = sample_s;
    stats->rebuild_seconds = since(t1);
  }
  return out;
}

LevelSet deform_level_set(const LevelSet& source, const SweepMap& map, const GridDeformOptions& options,
                          GridDeformStats* stats) {
  const openvdb::FloatGrid& src = *source.impl().grid;
  const double h = src.voxelSize()[0];
  auto make_field = [&]() -> LocalField {
    // One accessor per task (it caches the last nodes it visited).
    auto accessor = std::make_shared<openvdb::FloatGrid::ConstAccessor>(src.getConstAccessor());
    return [&map, &src, accessor](const Vec3& l) {
      const Vec3 p = map.inverse_local(l);
      return double(trilinear(*accessor, src.transform().worldToIndex(openvdb::Vec3d(p.x(), p.y(), p.z()))));
    };
  };
  LevelSet out = sweep_level_set(map.target(), make_field, h, src.background() / h, options, stats);
  out.set_name(source.name().empty() ? "deformed" : source.name() + "_deformed");
  return out;
}

SurfaceDistance compare_surfaces(const LevelSet& a, const TriangleMesh& a_mesh, const TriangleMesh& b,
                                 double voxel_size) {
  // A wide band, so that a distance of several voxels is still measured, not the background.
  const LevelSet b_set = level_set_from_mesh(b, voxel_size, "deformed mesh", 12);
  SurfaceDistance d;
  double sum = 0;
  std::size_t count = 0;
  for (const auto& [mesh, set] : {std::pair{&a_mesh, &b_set}, std::pair{&b, &a}})
    for (const Vec3& p : mesh->positions) {
      const double e = std::abs(set->distance(p));
      d.hausdorff = std::max(d.hausdorff, e);
      sum += e;
      ++count;
    }
  d.mean = count ? sum / double(count) : 0;
  return d;
}

}  // namespace serpentine
