// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/atomic_write.h"

#include <unistd.h>

#include <algorithm>
#include <fstream>
#include <sstream>
#include <system_error>

#include "serpentine/core/error.h"

namespace serpentine {
namespace fs = std::filesystem;

namespace {
fs::path temporary_for(const fs::path& path) { return path.string() + ".tmp-" + std::to_string(getpid()); }

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}
}  // namespace

void OutputSet::add(fs::path path, std::string contents) {
  files_.emplace_back(std::move(path), std::move(contents));
}

std::vector<fs::path> OutputSet::paths() const {
  std::vector<fs::path> out;
  for (const auto& f : files_) out.push_back(f.first);
  return out;
}

void OutputSet::commit() {
  if (committed_) throw InternalError("an output set committed twice");
  std::vector<fs::path> written;
  auto fail = [&](const fs::path& path, const std::string& what) {
    for (const auto& t : written) remove_quietly(t);
    throw IoError(path.string(), what);
  };
  // Step 1: every file to its temporary.
  for (const auto& [path, contents] : files_) {
    std::error_code ec;
    if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
    if (ec) fail(path.parent_path(), "cannot create directory: " + ec.message());
    const fs::path tmp = temporary_for(path);
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) fail(path, "cannot be written");
    written.push_back(tmp);
    out.write(contents.data(), std::streamsize(contents.size()));
    out.close();
    if (!out) fail(path, "write failed (disk full?)");
  }
  // Step 2: rename all into place.
  for (const auto& [path, contents] : files_) {
    std::error_code ec;
    fs::rename(temporary_for(path), path, ec);
    if (ec) fail(path, "cannot be renamed into place: " + ec.message());
  }
  for (auto& f : files_) std::string().swap(f.second);  // the bytes are on disk; the paths stay
  committed_ = true;
}

void write_file_atomically(const fs::path& path, const std::string& contents) {
  OutputSet out;
  out.add(path, contents);
  out.commit();
}

InputKind check_input_file(const fs::path& path, bool allow_directory) {
  const std::string source = path.string();
  if (path.empty()) throw InputError("", "file", "a file path expected, got an empty one");
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);  // follows symlinks
  if (ec) {
    if (ec == std::errc::too_many_symbolic_link_levels)
      throw InputError(source, "file", "a file expected; the path is a loop of symbolic links");
    if (ec == std::errc::no_such_file_or_directory || ec == std::errc::not_a_directory)
      throw InputError(source, "file", "does not exist");
    throw InputError(source, "file", "cannot be read: " + ec.message());
  }
  switch (st.type()) {
    case fs::file_type::regular:
      return InputKind::file;
    case fs::file_type::directory:
      if (allow_directory) return InputKind::directory;
      throw InputError(source, "file", "a file expected, got a directory");
    case fs::file_type::not_found:
      throw InputError(source, "file", "does not exist");
    case fs::file_type::fifo:
      throw InputError(source, "file", "a regular file expected, got a FIFO (named pipe)");
    case fs::file_type::character:
    case fs::file_type::block:
      throw InputError(source, "file", "a regular file expected, got a device");
    case fs::file_type::socket:
      throw InputError(source, "file", "a regular file expected, got a socket");
    default:
      throw InputError(source, "file", "a regular file expected");
  }
}

fs::path detached_file(const fs::path& header, const std::string& name, const std::string& field) {
  const fs::path dir = fs::weakly_canonical(fs::absolute(header).parent_path());
  const fs::path file = fs::weakly_canonical(dir / name);
  const auto mismatch = std::mismatch(dir.begin(), dir.end(), file.begin(), file.end());
  if (name.empty() || fs::path(name).is_absolute() || mismatch.first != dir.end())
    throw InputError(header.string(), field,
                     "a data file beside the header or in a folder below it expected, got '" + name + "'");
  return file;
}

std::string read_file(const fs::path& path) {
  check_input_file(path);
  std::error_code ec;
  const std::uintmax_t size = fs::file_size(path, ec);
  std::ifstream in(path, std::ios::binary);
  if (ec || !in) throw InputError(path.string(), "file", "cannot be read");
  std::string bytes(size, '\0');
  in.read(bytes.data(), std::streamsize(size));
  if (std::uintmax_t(in.gcount()) != size)
    throw InputError(path.string(), "file", "cannot be read (it changed while being read)");
  return bytes;
}

}  // namespace serpentine
