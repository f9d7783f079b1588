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
  /// Writes every queued file to `<path>.tmp-<pid>`, then renames each into place.
  /// @throw IoError naming the file that could not be written; no temporary is left behind.
  void commit();
  /// The paths queued, in order.
  std::vector<std::filesystem::path> paths() const;

 private:
  std::vector<std::pair<std::filesystem::path, std::string>> files_;
};

/// Writes one file atomically (an OutputSet of one).
void write_file_atomically(const std::filesystem::path& path, const std::string& contents);

/// Reads a whole file. @throw InputError (`<path>: file: cannot be read`) when it cannot be opened.
std::string read_file(const std::filesystem::path& path);

}  // namespace serpentine
