// SPDX-License-Identifier: GPL-3.0-or-later
// read_volume / encode_volume: the dispatch by format, and the files of the formats formats.cpp parses.
#include "serpentine/volume/volume_io.h"

#include <fmt/format.h>

#include "readers.h"
#include "serpentine/core/atomic_write.h"
#include "serpentine/core/error.h"

namespace serpentine {
namespace detail {

// ---- raw + JSON sidecar ----

Volume read_raw(const std::filesystem::path& path) {
  // path is either the sidecar (.json) or the data file next to one.
  std::filesystem::path header_path = path;
  if (path.extension() != ".json") {
    header_path = path.string() + ".json";
    if (!std::filesystem::exists(header_path))
      header_path = std::filesystem::path(path).replace_extension(".json");
  }
  if (!std::filesystem::exists(header_path))
    throw InputError(path.string(), "header",
                     "a sidecar header " + path.string() + ".json expected beside raw data");
  const std::string source = header_path.string();
  const RawHeader h = parse_raw_header(read_file(header_path), source);
  std::filesystem::path data = h.data_file.empty() ? std::filesystem::path(header_path).replace_extension("")
                                                   : detached_file(header_path, h.data_file, "data");
  if (path.extension() != ".json") data = path;
  return decode_raw(h, read_file(data), data.string());
}

}  // namespace detail

// ---- label lookup tables ----

LabelTable read_label_table(const std::filesystem::path& path) {
  return parse_label_table(read_file(path), path.string());
}

// ---- dispatch ----

Volume read_volume(const std::filesystem::path& path) {
  if (check_input_file(path, true) == InputKind::directory) return detail::read_dicom_series(path);
  for (const char* ext : {".nrrd", ".nhdr", ".nii", ".nii.gz", ".mha", ".mhd"})
    if (has_suffix(path, ext)) return detail::read_itk(path);
  if (has_suffix(path, ".inr") || has_suffix(path, ".inr.gz")) return detail::read_inr(path);
  if (has_suffix(path, ".vdb")) return detail::read_vdb_volume(path);
  if (has_suffix(path, ".raw") || has_suffix(path, ".json")) return detail::read_raw(path);
  throw InputError(
      path.string(), "format",
      "a volume expected: .nrrd, .nhdr, .nii, .nii.gz, .mha, .mhd, .inr, .inr.gz, .vdb, .raw (+ .json "
      "sidecar) or a DICOM directory");
}

std::string volume_format_name(const std::filesystem::path& path) {
  if (std::filesystem::is_directory(path)) return "DICOM series";
  if (has_suffix(path, ".nrrd") || has_suffix(path, ".nhdr")) return "NRRD";
  if (has_suffix(path, ".nii") || has_suffix(path, ".nii.gz")) return "NIfTI";
  if (has_suffix(path, ".mha") || has_suffix(path, ".mhd")) return "MetaImage";
  if (has_suffix(path, ".inr") || has_suffix(path, ".inr.gz")) return "INRIMAGE";
  if (has_suffix(path, ".vdb")) return "OpenVDB";
  return "raw";
}

std::string writable_volume_extension(const std::filesystem::path& path) {
  for (const char* ext : {".nii.gz", ".nrrd", ".nhdr", ".nii", ".mha", ".mhd", ".vdb"})
    if (has_suffix(path, ext)) return ext;
  return "";
}

std::vector<std::pair<std::filesystem::path, std::string>> encode_volume(const Volume& volume,
                                                                         const std::filesystem::path& path) {
  if (path.extension().empty()) return detail::encode_dicom_series(volume, path);  // a directory
  if (has_suffix(path, ".vdb")) return {{path, detail::encode_vdb_volume(volume, path.stem().string())}};
  return detail::encode_itk(volume, path);
}

}  // namespace serpentine
