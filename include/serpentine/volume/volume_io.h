// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Reading and writing volumes, one reader per format family:
///
/// | format | files | read by |
/// |---|---|---|
/// | NRRD | .nrrd, .nhdr (+ raw or gzip data) | ITK (NrrdImageIO) |
/// | NIfTI | .nii, .nii.gz | ITK (NiftiImageIO) |
/// | MetaImage | .mha, .mhd (+ .raw) | ITK (MetaImageIO) |
/// | DICOM series | a directory | ITK (GDCMImageIO, GDCMSeriesFileNames) |
/// | INRIMAGE | .inr, .inr.gz | CGAL ImageIO |
/// | OpenVDB | .vdb (the first float grid) | OpenVDB |
/// | raw + sidecar | X.raw with X.raw.json or X.json | Serpentine (parse_raw_header) |
///
/// The serpentine_volume target's readers and writers; the formats we parse ourselves (raw
/// sidecars, label tables) are serpentine_volume_formats', in formats.h.
///
/// Every reader checks the header before allocating (check_allocation) and refuses truncated data,
/// unsupported types and NaN values with an InputError naming the file.

#include <filesystem>
#include <string>

#include "serpentine/volume/formats.h"
#include "serpentine/volume/volume.h"

namespace serpentine {

/// Reads a volume (a file, or a directory holding one DICOM series). @throw InputError
Volume read_volume(const std::filesystem::path& path);

/// Encodes `volume` in the format `path`'s extension names (.nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd,
/// .vdb; no extension: a directory of DICOM slices, 8/16-bit integers), with `type` as the stored
/// scalar type. Returns {file name → bytes}: one entry, or two for
/// formats with detached data (.nhdr, .mhd). Nothing is written; queue the bytes in an OutputSet.
std::vector<std::pair<std::filesystem::path, std::string>> encode_volume(const Volume& volume,
                                                                         const std::filesystem::path& path);

/// The extension (".nii.gz", ".nrrd", ...) of a file format encode_volume writes, lower case, or ""
/// when `path` is not such a file.
std::string writable_volume_extension(const std::filesystem::path& path);

/// The format family of a path, as `volume info` names it: "NRRD", "NIfTI", "MetaImage",
/// "DICOM series", "INRIMAGE", "OpenVDB", "raw".
std::string volume_format_name(const std::filesystem::path& path);

/// Reads and parses a label lookup table file.
LabelTable read_label_table(const std::filesystem::path& path);

}  // namespace serpentine
