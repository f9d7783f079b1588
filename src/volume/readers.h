// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
// The readers and writers behind read_volume / encode_volume, one per format family, and the
// conversions they share. Internal to the volume stage.
#include <cstdint>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "serpentine/volume/volume.h"

namespace serpentine::detail {

/// "ITK 5.2.1".
std::string itk_version();

Volume read_itk(const std::filesystem::path& path);          // NRRD, NIfTI, MetaImage
Volume read_dicom_series(const std::filesystem::path& dir);  // a directory of one DICOM series
Volume read_inr(const std::filesystem::path& path);          // INRIMAGE (CGAL ImageIO)
Volume read_vdb_volume(const std::filesystem::path& path);   // the first float grid of a .vdb
Volume read_raw(const std::filesystem::path& path);          // raw + JSON sidecar

std::vector<std::pair<std::filesystem::path, std::string>> encode_itk(const Volume& volume,
                                                                      const std::filesystem::path& path);
/// One DICOM file per slice (8/16-bit integer volumes), one study and series.
std::vector<std::pair<std::filesystem::path, std::string>> encode_dicom_series(
    const Volume& volume, const std::filesystem::path& dir);
std::string encode_vdb_volume(const Volume& volume, const std::string& name);

/// The first `n` bytes of a file, gzip-compressed or not (fewer when it is shorter).
/// @throw InputError (`<path>: file: cannot be read`)
std::string read_start(const std::filesystem::path& path, std::size_t n);

/// The bytes a file holds once decompressed (gzip, or none), counted up to `limit`: whether
/// compressed data is as long as its header says, without allocating it.
double stream_size(const std::filesystem::path& path, double limit);

/// Bytes per voxel of a stored type.
std::size_t scalar_size(ScalarType type);

/// Calls f(T{}) with T the C++ type of `type` (std::uint8_t ... double).
template <class F>
void visit_scalar(ScalarType type, F&& f) {
  switch (type) {
    case ScalarType::u8:
      return f(std::uint8_t{});
    case ScalarType::i8:
      return f(std::int8_t{});
    case ScalarType::u16:
      return f(std::uint16_t{});
    case ScalarType::i16:
      return f(std::int16_t{});
    case ScalarType::u32:
      return f(std::uint32_t{});
    case ScalarType::i32:
      return f(std::int32_t{});
    case ScalarType::f32:
      return f(float{});
    case ScalarType::f64:
      return f(double{});
  }
}

/// `count` values from `first` stored as `type` (native byte order): what the writers hand ITK.
std::string from_float(const float* first, std::size_t count, ScalarType type);

/// Converts `count` voxels of `type` at `data` to float; throws InputError(source, "data", ...) on a
/// NaN or infinite value, naming the first voxel.
std::vector<float> to_float(const void* data, ScalarType type, std::size_t count, const std::string& source);

/// The checks every header gets before its data is allocated: positive dims, positive spacing,
/// an invertible direction, memory. @param field the header field that gave the dims
void check_geometry(const VolumeGeometry& geometry, ScalarType type, const std::string& source);

}  // namespace serpentine::detail

namespace serpentine::detail {

/// What an INRIMAGE-4 header says, parsed by us before CGAL allocates anything.
struct InrHeader {
  VolumeGeometry geometry;
  ScalarType type = ScalarType::u8;
  int vdim = 1;
  std::size_t header_bytes = 0;  ///< through the "##}\n" line
};

/// Parses the start of an INRIMAGE-4 file (at least its header). @throw InputError
InrHeader parse_inr_header(const std::string& bytes, const std::string& source);

}  // namespace serpentine::detail
