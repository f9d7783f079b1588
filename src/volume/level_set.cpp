// SPDX-License-Identifier: GPL-3.0-or-later
// OpenVDB level sets and their meshes (docs/volumes.md). Masks are in mask.cpp, .vdb files in
// vdb_io.cpp, the resolution pyramid in pyramid.cpp.
//
// A level set is built without resampling the source: the scalar field iso - value is stored on
// the volume's own voxels, in a grid whose affine transform is the volume's placement (anisotropic
// spacing and direction cosines included); level_set_from_field meshes that field's zero crossing
// (volumeToMesh), rasterizes the mesh back as an unsigned distance on an axis-aligned grid of cubic
// voxels (meshToVolume) and takes each band voxel's sign from the field, so cavities stay.
#include <fmt/format.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>
#include <openvdb/tools/Interpolation.h>
#include <openvdb/tools/LevelSetFilter.h>
#include <openvdb/tools/MeshToVolume.h>
#include <openvdb/tools/Morphology.h>
#include <openvdb/tools/SignedFloodFill.h>
#include <openvdb/tools/VolumeToMesh.h>
#include <openvdb/tree/LeafManager.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <mutex>
#include <sstream>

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

}  // namespace

LevelSet level_set_from_volume(const Volume& volume, double iso, const LevelSetOptions& options,
                               std::optional<Region> region) {
  ensure_openvdb();
  const auto& g = volume.geometry;
  const Region r = region.value_or(Region{{0, 0, 0}, {g.dims[0] - 1, g.dims[1] - 1, g.dims[2] - 1}});
  const auto [lo, hi] = volume.range();
  // Outside the grid counts as outside: a value below iso.
  const double outside = std::min(lo, iso) - std::max(1.0, hi - lo);
  const float background = static_cast<float>(iso - outside);
  // One voxel of margin, so a structure touching the region's border is closed there.
  const openvdb::CoordBBox bbox(openvdb::Coord(r.first[0] - 1, r.first[1] - 1, r.first[2] - 1),
                                openvdb::Coord(r.second[0] + 1, r.second[1] + 1, r.second[2] + 1));
  require_memory(double(bbox.volume()) * sizeof(float) * 3, "the level set's grid", "volume",
                 "level (lower the resolution, or give a box)");
  openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(bbox, background);
  tbb::parallel_for(bbox.min().z(), bbox.max().z() + 1, [&](int k) {
    for (int j = bbox.min().y(); j <= bbox.max().y(); ++j)
      for (int i = bbox.min().x(); i <= bbox.max().x(); ++i) {
        const bool in_grid = i >= 0 && j >= 0 && k >= 0 && i < g.dims[0] && j < g.dims[1] && k < g.dims[2];
        const bool in_region = i >= r.first[0] && j >= r.first[1] && k >= r.first[2] && i <= r.second[0] &&
                               j <= r.second[1] && k <= r.second[2];
        const double v = in_grid && in_region ? volume.at(i, j, k) : outside;
        dense.setValue(openvdb::Coord(i, j, k), static_cast<float>(iso - v));
      }
  });
  auto field = openvdb::FloatGrid::create(background);
  field->setTransform(openvdb_transform(g));
  openvdb::tools::copyFromDense(dense, *field, 0.0f);

  const double h = options.voxel_size > 0 ? options.voxel_size : g.spacing.minCoeff();
  LevelSet out = level_set_from_field(*field, h, options.half_width);
  out.set_name("structure");
  if (options.smoothing > 0) {
    // Constrained smoothing (docs/volumes.md, "Smoothing"): the Gaussian passes, with the distance
    // kept within half a voxel of the unsmoothed one, so the surface stays inside the voxels'
    // staircase. Unconstrained, one pass shrank a tube 2.5 voxels in radius to half a voxel.
    openvdb::FloatGrid& grid = *out.impl().grid;
    const openvdb::FloatGrid::Ptr raw = grid.deepCopy();
    openvdb::tools::LevelSetFilter<openvdb::FloatGrid> filter(grid);
    for (int pass = 0; pass < options.smoothing; ++pass) filter.gaussian(1);
    const float tolerance = 0.5f * static_cast<float>(h);
    const auto accessor = raw->getConstAccessor();
    for (auto it = grid.beginValueOn(); it; ++it) {
      const float unsmoothed = accessor.getValue(it.getCoord());
      it.setValue(std::clamp(*it, unsmoothed - tolerance, unsmoothed + tolerance));
    }
  }
  return out;
}

namespace {

// A narrow band's needs, checked before OpenVDB allocates it (docs/architecture.md, "Errors"): its
// voxels are about the surface's area over h², times the band's width (both sides), and the
// conversion holds a float and an index grid beside them (about 12 bytes a voxel with the trees).
// The grid's coordinates are 32-bit: the surface's extent must span fewer than 10^7 voxels. A voxel
// size of 0.0001 mm ran OpenVDB out of memory (an abort in a worker thread) or into "Non-zero scale
// values required".
void require_band(const std::vector<openvdb::Vec3s>& world_points, const std::vector<openvdb::Vec4I>& quads,
                  double h, double half_width) {
  if (world_points.empty()) return;
  double area = 0;
  openvdb::Vec3s lo = world_points.front(), hi = lo;
  for (const auto& p : world_points)
    lo = openvdb::math::minComponent(lo, p), hi = openvdb::math::maxComponent(hi, p);
  for (const auto& q : quads) {
    const auto& a = world_points[q[0]];
    area += 0.5 * double(((world_points[q[1]] - a).cross(world_points[q[2]] - a)).length());
    if (q[3] != openvdb::util::INVALID_IDX)
      area += 0.5 * double(((world_points[q[2]] - a).cross(world_points[q[3]] - a)).length());
  }
  const double extent = double((hi - lo).length());
  if (!(extent / h < 1e7))
    throw InputError(
        "volume", "voxel_size",
        fmt::format("a voxel size above {:.3g} expected for a structure {:.4g} across (OpenVDB's "
                    "grids span at most 10^7 voxels), got {:.3g}",
                    extent / 1e7, extent, h));
  const double voxels = area / (h * h) * 2 * half_width;
  require_memory(voxels * 12, fmt::format("the level set's narrow band at voxel size {:.3g}", h), "volume",
                 "voxel_size");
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

}  // namespace

LevelSet level_set_from_field(const openvdb::FloatGrid& field, double h, double half_width) {
  ensure_openvdb();
  auto xform = voxel_transform(h);
  const float width = static_cast<float>(half_width);
  // The zero crossing of the field as a mesh, then its distance on cubic voxels, as OpenVDB's
  // levelSetRebuild does, but unsigned: mesh-to-volume tells inside from outside by sweeping in
  // from the grid's exterior, so an enclosed cavity (the skull's around the brain, a hollow organ)
  // would come out filled. The field knows the true side: each narrow-band voxel takes its sign
  // from it, then the tiles are flood-filled from the band.
  std::vector<openvdb::Vec3s> points;
  std::vector<openvdb::Vec3I> triangles;
  std::vector<openvdb::Vec4I> quads;
  openvdb::tools::volumeToMesh(field, points, triangles, quads, 0.0);
  quads.reserve(quads.size() + triangles.size());
  for (const auto& t : triangles) quads.emplace_back(t[0], t[1], t[2], openvdb::util::INVALID_IDX);
  require_band(points, quads, h, half_width);
  for (auto& p : points) p = xform->worldToIndex(p);
  openvdb::tools::QuadAndTriangleDataAdapter<openvdb::Vec3s, openvdb::Vec4I> mesh(points, quads);
  auto impl = std::make_unique<LevelSet::Impl>();
  impl->grid = openvdb::tools::meshToVolume<openvdb::FloatGrid>(mesh, *xform, width, width,
                                                                openvdb::tools::UNSIGNED_DISTANCE_FIELD);
  openvdb::tree::LeafManager<openvdb::FloatTree> leaves(impl->grid->tree());
  leaves.foreach ([&](openvdb::FloatTree::LeafNodeType& leaf, std::size_t) {
    const auto accessor = field.getConstAccessor();
    openvdb::tools::GridSampler<openvdb::FloatGrid::ConstAccessor, openvdb::tools::BoxSampler> side(
        accessor, field.transform());
    for (auto it = leaf.beginValueOn(); it; ++it)
      if (side.wsSample(impl->grid->indexToWorld(it.getCoord())) < 0) it.setValue(-*it);  // inside
  });
  openvdb::tools::signedFloodFill(impl->grid->tree());

  impl->grid->setGridClass(openvdb::GRID_LEVEL_SET);
  return LevelSet(std::move(impl));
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
  {
    std::vector<openvdb::Vec4I> quads;
    for (const auto& t : triangles) quads.emplace_back(t[0], t[1], t[2], openvdb::util::INVALID_IDX);
    try {
      require_band(points, quads, voxel_size, half_width);
    } catch (const InputError& e) {
      throw e.with_source(source);
    }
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
