// SPDX-License-Identifier: GPL-3.0-or-later
// .vdb files: level sets written and read, and a volume as a dense float grid (OpenVDB's io).
#include <fmt/format.h>
#include <openvdb/io/Stream.h>
#include <openvdb/openvdb.h>
#include <openvdb/tools/Dense.h>

#include <cstdint>
#include <sstream>

#include "readers.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"
#include "serpentine/volume/level_set.h"
#include "serpentine/volume/openvdb_support.h"

namespace serpentine {

std::string vdb_bytes(const openvdb::GridPtrVec& grids) {
  std::ostringstream out(std::ios::binary);
  openvdb::io::Stream(out).write(grids);
  std::string bytes = out.str();
  // The header: magic (8 bytes), file version and library version (3 x 4), the grid offsets flag
  // (1), then the UUID as 36 characters, 8-4-4-4-12 hex digits. OpenVDB draws it at random; ours
  // is a hash of what follows it, so equal grids give equal files (docs/architecture.md,
  // "Determinism").
  constexpr std::size_t at = 21, length = 36;
  if (bytes.size() < at + length || bytes[at + 8] != '-' || bytes[at + 13] != '-' || bytes[at + 18] != '-' ||
      bytes[at + 23] != '-')
    return bytes;
  std::uint64_t a = 0xcbf29ce484222325ull, b = 0x84222325cbf29ce4ull;
  for (std::size_t i = at + length; i < bytes.size(); ++i) {
    const auto c = std::uint64_t(static_cast<unsigned char>(bytes[i]));
    a = (a ^ c) * 0x100000001b3ull;
    b = (b ^ c) * 0x100000001b3ull + (b >> 29);
  }
  const std::string uuid = fmt::format("{:08x}-{:04x}-{:04x}-{:04x}-{:012x}", a >> 32, (a >> 16) & 0xffff,
                                       a & 0xffff, b >> 48, b & 0xffffffffffffull);
  bytes.replace(at, length, uuid);
  return bytes;
}

std::string encode_vdb(const std::vector<const LevelSet*>& grids) {
  ensure_openvdb();
  openvdb::GridPtrVec vec;
  for (const LevelSet* ls : grids) vec.push_back(ls->impl().grid);
  return vdb_bytes(vec);
}

namespace {
openvdb::FloatGrid::Ptr first_float_grid(const std::filesystem::path& path) {
  ensure_openvdb();
  const std::string source = path.string();
  try {
    check_input_file(path);  // openvdb::io::File would wait on a FIFO
    openvdb::io::File file(source);
    file.open(false);
    openvdb::GridPtrVecPtr grids = file.getGrids();
    file.close();
    for (const auto& base : *grids)
      if (auto g = openvdb::gridPtrCast<openvdb::FloatGrid>(base)) return g;
    throw InputError(source, "grids", "a float grid expected; the file has none");
  } catch (const openvdb::Exception& e) {
    throw InputError(source, "data", std::string("not a readable .vdb file: ") + e.what());
  }
}
}  // namespace

LevelSet read_vdb_level_set(const std::filesystem::path& path) {
  auto impl = std::make_unique<LevelSet::Impl>();
  impl->grid = first_float_grid(path);
  if (!impl->grid->hasUniformVoxels())
    throw InputError(path.string(), "transform", "a level set with cubic voxels expected");
  return LevelSet(std::move(impl));
}

namespace detail {

Volume read_vdb_volume(const std::filesystem::path& path) {
  const auto grid = first_float_grid(path);
  const std::string source = path.string();
  if (!grid->transform().isLinear()) throw InputError(source, "transform", "a linear transform expected");
  openvdb::CoordBBox bbox;
  if (const auto dims = grid->getMetadata<openvdb::Vec3IMetadata>("serpentine_dims")) {
    bbox = openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(dims->value()) - openvdb::Coord(1));
  } else {
    bbox = grid->evalActiveVoxelBoundingBox();
  }
  if (bbox.empty()) throw InputError(source, "grid", "an empty grid; no voxels to read");
  Volume v;
  auto& g = v.geometry;
  const auto dim = bbox.dim();
  g.dims = {dim.x(), dim.y(), dim.z()};
  const auto& xf = grid->transform();
  const auto o = xf.indexToWorld(bbox.min());
  g.origin = Vec3(o.x(), o.y(), o.z());
  for (int a = 0; a < 3; ++a) {
    openvdb::Coord step = bbox.min();
    step[a] += 1;
    const auto w = xf.indexToWorld(step) - o;
    const Vec3 axis(w.x(), w.y(), w.z());
    g.spacing[a] = axis.norm();
    g.direction.col(a) = axis / axis.norm();
  }
  v.type = ScalarType::f32;
  check_geometry(g, v.type, source);
  v.values.resize(g.voxel_count());
  openvdb::tools::Dense<float, openvdb::tools::LayoutXYZ> dense(bbox, v.values.data());
  openvdb::tools::copyToDense(*grid, dense);
  return v;
}

std::string encode_vdb_volume(const Volume& volume, const std::string& name) {
  ensure_openvdb();
  const auto& d = volume.geometry.dims;
  const openvdb::CoordBBox bbox(openvdb::Coord(0), openvdb::Coord(d[0] - 1, d[1] - 1, d[2] - 1));
  openvdb::tools::Dense<const float, openvdb::tools::LayoutXYZ> dense(bbox, volume.values.data());
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->setTransform(openvdb_transform(volume.geometry));
  openvdb::tools::copyFromDense(dense, *grid, 0.0f);
  grid->setName(name);
  grid->setGridClass(openvdb::GRID_FOG_VOLUME);
  grid->insertMeta("serpentine_dims", openvdb::Vec3IMetadata(openvdb::Vec3i(d[0], d[1], d[2])));
  return vdb_bytes(openvdb::GridPtrVec{grid});
}

}  // namespace detail

}  // namespace serpentine
