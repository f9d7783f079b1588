// SPDX-License-Identifier: GPL-3.0-or-later
// Point radiation into an OpenVDB sculpting grid, constrained by labels; the drill tool.
#include "serpentine/sculpt/sculpt.h"

#include <fmt/format.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/volume/openvdb_support.h"

namespace serpentine {

bool SculptConstraint::allows(int label) const {
  if (std::find(forbidden.begin(), forbidden.end(), label) != forbidden.end()) return false;
  return only.empty() || std::find(only.begin(), only.end(), label) != only.end();
}

double RadiationParams::sigma() const { return radius / std::sqrt(2.0 * std::log(1.0 / threshold)); }
double RadiationParams::reach() const { return sigma() * std::sqrt(2.0 * std::log(1.0 / cutoff)); }

struct SculptGrid::Impl {
  openvdb::FloatGrid::Ptr grid;
};

SculptGrid::SculptGrid(const VolumeGeometry& grid, const RadiationParams& params,
                       const SculptConstraint& constraint, const Volume* labels)
    : impl_(std::make_unique<Impl>()),
      grid_(grid),
      params_(params),
      constraint_(constraint),
      labels_(labels) {
  ensure_openvdb();
  impl_->grid = openvdb::FloatGrid::create(0.0f);
  impl_->grid->setName("sculpt");
  impl_->grid->setGridClass(openvdb::GRID_FOG_VOLUME);
  impl_->grid->setTransform(openvdb_transform(grid));
}
SculptGrid::~SculptGrid() = default;
SculptGrid::SculptGrid(SculptGrid&&) noexcept = default;
SculptGrid& SculptGrid::operator=(SculptGrid&&) noexcept = default;

void SculptGrid::radiate(const Vec3& world) {
  const double s = params_.sigma(), reach = params_.reach();
  const Vec3 c = grid_.world_to_index(world);
  // The footprint's index-space bounds: the reach in voxels along the shortest spacing bounds it.
  const double r = reach / grid_.spacing.minCoeff();
  const auto& d = grid_.dims;
  int lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    lo[a] = std::max(0, static_cast<int>(std::floor(c[a] - r)));
    hi[a] = std::min(d[a] - 1, static_cast<int>(std::ceil(c[a] + r)));
  }
  const Eigen::Matrix3d m = grid_.index_to_world_matrix();
  auto acc = impl_->grid->getAccessor();
  for (int k = lo[2]; k <= hi[2]; ++k)
    for (int j = lo[1]; j <= hi[1]; ++j)
      for (int i = lo[0]; i <= hi[0]; ++i) {
        const double dist2 = (m * (Vec3(i, j, k) - c)).squaredNorm();
        if (dist2 > reach * reach) continue;
        const double w = std::exp(-dist2 / (2 * s * s));
        if (w < params_.cutoff) continue;
        // The constraint, voxel by voxel: a footprint straddling a protected region removes only
        // the allowed part (thesis Figure 5.3).
        if (labels_ && !constraint_.allows(static_cast<int>(labels_->at(i, j, k)))) continue;
        const openvdb::Coord ijk(i, j, k);
        acc.setValue(ijk, acc.getValue(ijk) + static_cast<float>(w));
      }
  ++footprints_;
}

void SculptGrid::radiate(const std::vector<Vec3>& points) {
  for (const Vec3& p : points) radiate(p);
}

double SculptGrid::value(int i, int j, int k) const {
  return impl_->grid->getConstAccessor().getValue(openvdb::Coord(i, j, k));
}

std::size_t SculptGrid::touched_voxels() const { return impl_->grid->activeVoxelCount(); }

Volume SculptGrid::removed_mask() const {
  Volume mask;
  mask.geometry = grid_;
  mask.type = ScalarType::u8;
  mask.values.assign(grid_.voxel_count(), 0.0f);
  for (auto it = impl_->grid->cbeginValueOn(); it; ++it) {
    if (*it < params_.threshold) continue;
    const openvdb::Coord ijk = it.getCoord();
    mask.values[mask.index(ijk.x(), ijk.y(), ijk.z())] = 1.0f;
  }
  return mask;
}

std::string SculptGrid::encode_vdb() const { return vdb_bytes(openvdb::GridPtrVec{impl_->grid}); }

void SculptGrid::load_vdb(const std::filesystem::path& path) {
  const std::string source = path.string();
  openvdb::GridBase::Ptr base;
  try {
    check_input_file(path);  // openvdb::io::File would wait on a FIFO
    openvdb::io::File file(source);
    file.open(false);
    if (file.hasGrid("sculpt")) base = file.readGrid("sculpt");
    file.close();
  } catch (const openvdb::Exception& e) {
    throw InputError(source, "file", fmt::format("a readable .vdb file expected ({})", e.what()));
  }
  const auto saved = openvdb::gridPtrCast<openvdb::FloatGrid>(base);
  if (!saved)
    throw InputError(source, "sculpt",
                     "a float grid named 'sculpt' expected (serpentine sculpt's sculpt.vdb)");
  // The same placement: a sculpt saved on another volume's voxels does not apply to this one.
  if (!(saved->transform() == impl_->grid->transform()))
    throw InputError(source, "sculpt",
                     "a sculpt saved on this label volume's grid (same voxels and placement) expected");
  auto acc = impl_->grid->getAccessor();
  const auto& d = grid_.dims;
  for (auto it = saved->cbeginValueOn(); it; ++it) {
    const openvdb::Coord ijk = it.getCoord();
    if (ijk.x() < 0 || ijk.y() < 0 || ijk.z() < 0 || ijk.x() >= d[0] || ijk.y() >= d[1] || ijk.z() >= d[2])
      throw InputError(source, "sculpt", "values on the label volume's voxels only expected");
    acc.setValue(ijk, acc.getValue(ijk) + *it);
  }
}

namespace {

// The outward normal of the material at a voxel: minus the gradient of its occupancy, from the
// 3x3x3 neighbourhood (Sobel-like sums, so single-voxel steps still give a direction).
Vec3 outward_normal(const Volume& material, int i, int j, int k, const Vec3& fallback) {
  const auto& d = material.geometry.dims;
  Vec3 grad(0, 0, 0);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        const int x = i + dx, y = j + dy, z = k + dz;
        const double v =
            x >= 0 && y >= 0 && z >= 0 && x < d[0] && y < d[1] && z < d[2] && material.at(x, y, z) != 0;
        grad += v * Vec3(dx, dy, dz);
      }
  // Index-space gradient to a world direction (the inverse transpose of the index-to-world map).
  const Vec3 world = material.geometry.index_to_world_matrix().inverse().transpose() * grad;
  return world.norm() > 1e-12 ? Vec3(-world.normalized()) : fallback;
}

// Even-odd rule: a horizontal ray from `p` crosses the polygon's edges an odd number of times.
bool inside_polygon(const std::vector<Vec2>& polygon, const Vec2& p) {
  bool inside = false;
  for (std::size_t a = 0, b = polygon.size() - 1; a < polygon.size(); b = a++) {
    const Vec2 &u = polygon[a], &v = polygon[b];
    if ((u.y() > p.y()) != (v.y() > p.y()) &&
        p.x() < u.x() + (v.x() - u.x()) * (p.y() - u.y()) / (v.y() - u.y()))
      inside = !inside;
  }
  return inside;
}

}  // namespace

std::vector<Vec3> tool_points(const Volume& material, const SculptGrid& sculpt, const Camera& camera,
                              const ImageSize& image, const ToolStroke& stroke) {
  const auto& g = material.geometry;
  const double spacing = stroke.layer_spacing > 0 ? stroke.layer_spacing : 0.5 * sculpt.params().radius;
  const double step = 0.5 * g.spacing.minCoeff();
  const auto [lo, hi] = g.world_bounds();
  const double extent = (hi - lo).norm() + 2 * g.spacing.maxCoeff();
  const Vec3 centre = (lo + hi) / 2;
  // Tool-mask samples on a pixel grid, fine enough that neighbouring rays' points lie within a
  // kernel radius of each other at the volume's depth.
  const double view_depth = std::max(camera.view_depth(centre), 1e-9);
  const double mm_per_px = 2 * view_depth * std::tan(deg_to_rad(camera.fov_deg) / 2) / image.height;
  const double px_per_kernel = sculpt.params().radius / mm_per_px;
  const double px_step = std::max(0.25, std::min(stroke.radius_px, px_per_kernel));
  std::vector<Vec2> samples;
  const double r = stroke.radius_px;
  if (stroke.tool == Tool::laser) {
    // Segment s runs from point s to point s + 1; a single point is a segment of length 0.
    const std::size_t n = stroke.path_px.size();
    for (std::size_t s = 0; s + 1 < std::max<std::size_t>(n, 2) && n > 0; ++s) {
      const Vec2 a = stroke.path_px[s], b = stroke.path_px[std::min(s + 1, n - 1)];
      const Vec2 along = (b - a).norm() > 0 ? Vec2((b - a).normalized()) : Vec2(1, 0);
      const Vec2 across(-along.y(), along.x());
      for (double t = 0; t <= (b - a).norm(); t += px_step)
        for (double w = -r; w <= r; w += px_step) samples.push_back(a + t * along + w * across);
    }
  } else if (!stroke.polygon_px.empty()) {
    Vec2 lo_px = stroke.polygon_px.front(), hi_px = lo_px;
    for (const Vec2& v : stroke.polygon_px) lo_px = lo_px.cwiseMin(v), hi_px = hi_px.cwiseMax(v);
    const double poly_step = std::max(0.25, std::min((hi_px - lo_px).maxCoeff() / 2, px_per_kernel));
    for (double y = lo_px.y(); y <= hi_px.y(); y += poly_step)
      for (double x = lo_px.x(); x <= hi_px.x(); x += poly_step)
        if (inside_polygon(stroke.polygon_px, Vec2(x, y))) samples.push_back(Vec2(x, y));
  } else {
    for (double y = -r; y <= r; y += px_step)
      for (double x = -r; x <= r; x += px_step)
        if (x * x + y * y <= r * r) samples.push_back(stroke.centre_px + Vec2(x, y));
  }
  std::vector<Vec3> points;
  for (const Vec2& px : samples) {
    const Vec3 dir = camera.ray_direction(px, image).normalized();
    // March from where the ray meets the volume's bounding sphere to the first material voxel.
    const double t0 = std::max(0.0, (centre - camera.position).dot(dir) - extent / 2);
    for (double t = t0; t < t0 + extent; t += step) {
      const Vec3 p = camera.position + t * dir;
      const Vec3 ijk = g.world_to_index(p);
      const int i = static_cast<int>(std::lround(ijk.x())), j = static_cast<int>(std::lround(ijk.y())),
                k = static_cast<int>(std::lround(ijk.z()));
      if (i < 0 || j < 0 || k < 0 || i >= g.dims[0] || j >= g.dims[1] || k >= g.dims[2]) continue;
      if (material.at(i, j, k) == 0 || sculpt.removed(i, j, k)) continue;
      const Vec3 inward = stroke.tool == Tool::peel ? Vec3(-outward_normal(material, i, j, k, -dir)) : dir;
      for (double s = 0; s <= stroke.depth; s += spacing) points.push_back(p + s * inward);
      break;
    }
  }
  return points;
}

}  // namespace serpentine
