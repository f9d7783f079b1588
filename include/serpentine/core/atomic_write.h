// SPDX-License-Identifier: GPL-3.0-or-later
#pragma once
/// @file
/// Atomic output: every file of a command is written to a temporary name beside its target and
/// renamed into place only when all of them were written, and the set is rolled back when any
/// rename fails, so a failure leaves the target as it was. Interrupts wait for a commit to finish
/// (docs/architecture.md, "Output").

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
  /// Writes every queued file to `<path>.tmp-<pid>`, then renames each into place (an earlier file
  /// of the same name moved aside to `<path>.old-<pid>` and removed at the end); once. Directories
  /// are created as needed and each is locked (flock) while the set is committed, so two commands
  /// writing into one directory take turns. An interrupt (exit_on_interrupt) waits until the set
  /// is in place or rolled back.
  /// @throw IoError naming the file that failed; the files, earlier files and directories are then
  /// as they were before the call, and no temporary is left behind.
  void commit();
  /// The paths queued, in order (after commit(): the paths written).
  std::vector<std::filesystem::path> paths() const;

 private:
  std::vector<std::pair<std::filesystem::path, std::string>> files_;
  bool committed_ = false;  ///< the contents are gone, the paths kept
};

/// Makes SIGINT and SIGTERM end the program at once with exit code 130 or 143 and one line on
/// stderr, except inside a NoInterrupt section, whose end the exit waits for. Nothing a command
/// writes is on disk before its OutputSet commits, so an interrupt leaves nothing behind; once a
/// set is in place the command's work is done, and an interrupt from then on is held (the command
/// ends as it succeeded: exit codes 130 and 143 always mean nothing was written). Also
/// ignores SIGXFSZ, so a file-size limit fails a write (rolled back) instead of killing the
/// process. For programs (the command line); a library user keeps its own handlers.
void exit_on_interrupt();

/// A section an interrupt must not cut short (an output set being committed, a scratch directory
/// that exists): while any is alive, on any thread, an interrupt is held, and the program exits
/// when the last one ends.
class NoInterrupt {
 public:
  NoInterrupt();
  ~NoInterrupt();
  NoInterrupt(const NoInterrupt&) = delete;
  NoInterrupt& operator=(const NoInterrupt&) = delete;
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
