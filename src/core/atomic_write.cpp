// SPDX-License-Identifier: GPL-3.0-or-later
#include "serpentine/core/atomic_write.h"

#include <unistd.h>

#include <fstream>
#include <sstream>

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
  files_.clear();
}

void write_file_atomically(const fs::path& path, const std::string& contents) {
  OutputSet out;
  out.add(path, contents);
  out.commit();
}

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in || fs::is_directory(path)) throw InputError(path.string(), "file", "cannot be read");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace serpentine
