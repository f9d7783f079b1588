// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// The bytes Serpentine parses itself (the serpentine_volume_formats target, free of ITK, CGAL and
/// OpenVDB so the fuzz harnesses build with clang alone): raw-volume sidecars and label tables.

#include <cstddef>
#include <string>

#include "serpentine/volume/volume.h"

namespace serpentine {

/// The sidecar header of a raw volume, JSON:
/// `{"dims": [nx, ny, nz], "type": "uint16", "spacing": [..], "origin": [..], "direction": [9 values,
///  row-major], "endian": "little", "offset": 0, "data": "file.raw"}` (only dims and type required).
struct RawHeader {
  VolumeGeometry geometry;
  ScalarType type = ScalarType::u8;
  bool big_endian = false;
  std::size_t offset = 0;  ///< bytes to skip at the start of the data file
  std::string data_file;   ///< relative to the header; empty: the header's name without .json
};

/// Parses a raw sidecar header. @throw InputError naming `source` and the field
RawHeader parse_raw_header(const std::string& text, const std::string& source);

/// Decodes raw voxel bytes as the header describes. @throw InputError when `bytes` is too short
Volume decode_raw(const RawHeader& header, const std::string& bytes, const std::string& source);

/// Parses a label lookup table: ITK-SNAP label descriptions (`IDX R G B A VIS MSH "LABEL"`) or
/// 3D Slicer / FreeSurfer colour tables (`id name r g b [a]`, colours 0–255); `#` starts a comment.
/// @throw InputError naming `source` and the line
LabelTable parse_label_table(const std::string& text, const std::string& source);

/// A label table as an ITK-SNAP label description file (parse_label_table reads it back).
std::string format_label_table(const LabelTable& table);

}  // namespace serpentine
