// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Atomic output: every file of a command is written to a temporary name beside its target and
/// renamed into place only when all of them were written, so a failure leaves nothing half-written.

#include <filesystem>
#include <string>
#include <vector>

namespace serpentine {

/// A set of files written all together or not at all.
/// \code
///   OutputSet out;
///   out.add(dir / "curve.json", json_text);
///   out.add(dir / "path.svg", svg_text);
///   out.commit();  // creates dir if needed; throws IoError and removes every temporary on failure
/// \endcode
class OutputSet {
 public:
  /// Queues `contents` (bytes) for `path`.
  void add(std::filesystem::path path, std::string contents);
  /// Writes every queued file to `<path>.tmp-<pid>`, then renames each into place; once.
  /// @throw IoError naming the file that could not be written; no temporary is left behind.
  void commit();
  /// The paths queued, in order (after commit(): the paths written).
  std::vector<std::filesystem::path> paths() const;

 private:
  std::vector<std::pair<std::filesystem::path, std::string>> files_;
  bool committed_ = false;  ///< the contents are gone, the paths kept
};

/// Writes one file atomically (an OutputSet of one).
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

/// What an input path names, checked before any reader opens it.
enum class InputKind {
  file,       ///< a regular file (symlinks resolved)
  directory,  ///< a directory (a DICOM series)
};

/// Checks an input path before it is read: it exists, symlinks resolve (a loop is reported), and it
/// names a regular file, or a directory where `allow_directory` — never a FIFO, a device or a
/// socket, which a reader would wait on or read forever. The one check every reader makes.
/// @throw InputError (`<path>: file: ...`) naming what the path is and what was expected
InputKind check_input_file(const std::filesystem::path& path, bool allow_directory = false);

/// The file a header names for its data (a NRRD or MetaImage detached header, a raw volume's
/// sidecar): `name` relative to the header's folder, and there or in a folder below it, never an
/// absolute path or one that climbs out (a header naming "../../etc/passwd" was read as voxels).
/// @throw InputError (`<header>: <field>: ...`)
std::filesystem::path detached_file(const std::filesystem::path& header, const std::string& name,
                                    const std::string& field);

/// Reads a whole regular file (check_input_file first, then exactly its size).
/// @throw InputError (`<path>: file: ...`) when it is not a readable regular file
std::string read_file(const std::filesystem::path& path);

}  // namespace serpentine
